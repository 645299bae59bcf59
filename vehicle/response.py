"""The time response of a coach run: carbody, bogies, secondary elements."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

from ..errors import InputError
from ..frames import frame

__all__ = ["VehicleResponse", "RESPONSE_UNITS"]

#: Unit of every array field of :class:`VehicleResponse`.
RESPONSE_UNITS = {
    "time": "s",
    "acceleration_centre": "m/s^2",
    "acceleration_front": "m/s^2",
    "acceleration_rear": "m/s^2",
    "bounce": "m",
    "pitch": "rad",
    "bending": "m",
    "bogie_bounce": "m",
    "bogie_pitch": "rad",
    "element_compression": "m",
    "element_force": "N",
    "rail": "m",
    "primary_deflection": "m",
    "primary_force": "N",
    "wheel_load": "N",
    "carbody_modes": "m",
    "acceleration_floor": "m/s^2",
    "wheel_load_steps": "N",
}

#: Fields with one row per wheelset, leading first.
_PER_WHEELSET = ("rail", "primary_deflection", "primary_force", "wheel_load")


@dataclass(frozen=True)
class VehicleResponse:
    """Time series of one run; units in :data:`RESPONSE_UNITS`.

    Attributes
    ----------
    time : numpy.ndarray
        Output times [s].
    acceleration_centre, acceleration_front, acceleration_rear : numpy.ndarray
        Carbody vertical acceleration at the centre and above the front and
        rear bogie pivots [m/s^2].
    bounce : numpy.ndarray
        Carbody rigid bounce, modal coordinate [m].
    pitch : numpy.ndarray
        Carbody rigid pitch, nose up positive [rad].
    bending : numpy.ndarray
        First symmetric bending modal coordinate (mode shape 2 at the ends;
        the lowest flexible mode of a carbody that has none) [m].
    bogie_bounce, bogie_pitch : numpy.ndarray
        Front and rear bogie, shape (2, n) [m], [rad].
    element_names : tuple of str
        Secondary elements, e.g. "front_1".
    element_compression : numpy.ndarray
        Compression of each element, shape (elements, n) [m].
    element_force : numpy.ndarray
        Force of each element, positive in compression, shape (elements, n)
        [N]; with ``element_compression`` the in-vehicle hysteresis loops.
    rail : numpy.ndarray
        Rail height under each wheelset (with the wheel's own defects),
        leading first, shape (4, n) [m].
    speed : float
        Running speed [m/s].
    time_step : float
        Integration step [s].
    variant : str
        Secondary suspension variant.
    primary_deflection : numpy.ndarray
        Primary suspension compression of each wheelset, shape (4, n) [m].
    primary_force : numpy.ndarray
        Primary spring and damper force of each wheelset (dynamic part),
        shape (4, n) [N].
    wheel_load : numpy.ndarray or None
        Vertical wheel-rail force Q per wheel (half the wheelset's: the
        vertical plane loads both wheels alike), shape (4, n) [N]; None on
        the rigid track, which computes none.
    static_wheel_load : tuple of float or None
        Q0 per wheel of each wheelset, from statics [N].
    track_model : str
        The track model of the run.
    wheelset_positions : tuple of float or None
        Wheelset positions ahead of the carbody centre, leading first [m].
    carbody_modes : numpy.ndarray or None
        Every flexible modal coordinate of the carbody, shape (N, n), the
        one named "bending" being ``bending`` [m per unit shape].
    mode_names : tuple of str
        The carbody's flexible modes ("bending", "antisymmetric bending").
    floor_positions : tuple of float
        More rated floor positions ahead of the carbody centre [m].
    acceleration_floor : numpy.ndarray or None
        Carbody vertical acceleration at each of ``floor_positions``, shape
        (len(floor_positions), n) [m/s^2].
    wheel_load_steps : numpy.ndarray or None
        Q per wheel at every solver step where the output step is coarser,
        from ``wheel_load_steps_start`` to ``time[-1]``, shape (4, m) [N]: an
        impact rings faster than an output step may follow, so the track
        loading is rated from these (:meth:`step_wheel_load`). None where
        ``wheel_load`` is at every step already, and on the rigid track. The
        steps after the last output time (of a duration not a whole number
        of output steps; a scenario's always is) are not kept, as the
        output has none.
    wheel_load_steps_start : float or None
        Time of the first of ``wheel_load_steps`` [s].

    Raises
    ------
    InputError
        If ``wheel_load_steps`` does not run from its start to ``time[-1]``
        at ``time_step`` (an array cut without its times).
    """

    time: np.ndarray
    acceleration_centre: np.ndarray
    acceleration_front: np.ndarray
    acceleration_rear: np.ndarray
    bounce: np.ndarray
    pitch: np.ndarray
    bending: np.ndarray
    bogie_bounce: np.ndarray
    bogie_pitch: np.ndarray
    element_names: tuple
    element_compression: np.ndarray
    element_force: np.ndarray
    rail: np.ndarray
    speed: float
    time_step: float
    variant: str
    primary_deflection: np.ndarray | None = None
    primary_force: np.ndarray | None = None
    wheel_load: np.ndarray | None = None
    static_wheel_load: tuple | None = None
    track_model: str = "rigid"
    wheelset_positions: tuple | None = None
    carbody_modes: np.ndarray | None = None
    mode_names: tuple = ()
    floor_positions: tuple = ()
    acceleration_floor: np.ndarray | None = None
    wheel_load_steps: np.ndarray | None = None
    wheel_load_steps_start: float | None = None

    def __post_init__(self) -> None:
        if self.wheel_load_steps is None:
            return
        first = self.wheel_load_steps_start
        steps = self.wheel_load_steps.shape[-1]
        if first is None or round((self.time[-1] - first) / self.time_step) + 1 \
                != steps:
            raise InputError(
                f"wheel_load_steps has {steps} steps from t = {first} s, not every "
                f"step of {self.time_step:g} s up to the last output time "
                f"{self.time[-1]:g} s; allowed: a record cut with its start "
                "(VehicleResponse.after)")

    def __repr__(self) -> str:
        """One line: what the series are (the arrays: :meth:`to_pandas`)."""
        span = self.time[-1] - self.time[0] if self.time.size else 0.0
        return (f"VehicleResponse({self.variant}, {self.speed * 3.6:.4g} km/h, "
                f"{self.time.size} samples over {span:.4g} s, {self.track_model} "
                "track)")

    @classmethod
    def concatenate(cls, parts) -> VehicleResponse:
        """One response from consecutive segments of a run (in order)."""
        parts = list(parts)
        if not parts:
            raise InputError("no segments to join")
        changes = {}
        for f in fields(cls):
            value = getattr(parts[0], f.name)
            changes[f.name] = (np.concatenate([getattr(p, f.name) for p in parts],
                                              axis=-1)
                               if isinstance(value, np.ndarray) else value)
        return cls(**changes)

    def step_wheel_load(self) -> tuple[np.ndarray, np.ndarray]:
        """(time [s], Q per wheel (4, m) [N]) at every solver step.

        ``wheel_load`` itself where the output is at every step, else
        ``wheel_load_steps`` at its times.

        Raises
        ------
        InputError
            On the rigid track, which computes no wheel load.
        """
        if self.wheel_load is None:
            raise InputError("the rigid track model computes no wheel-rail force; "
                             "allowed: [track] model = contact or lumped")
        if self.wheel_load_steps is None:
            return self.time, self.wheel_load
        first = np.round(self.wheel_load_steps_start / self.time_step)
        steps = first + np.arange(self.wheel_load_steps.shape[-1])
        return steps * self.time_step, self.wheel_load_steps

    @property
    def sample_rate(self) -> float:
        """Output sampling rate, 1 / output interval [Hz]."""
        return 1.0 / float(np.median(np.diff(self.time)))

    def columns(self) -> dict[str, np.ndarray]:
        """Every time series as a flat column, named "quantity [unit]"."""
        out = {}
        sides = ("front", "rear")
        for f in fields(self):
            value = getattr(self, f.name)
            if not isinstance(value, np.ndarray) or f.name == "wheel_load_steps":
                continue  # the output times' columns only
            unit = RESPONSE_UNITS[f.name]
            if value.ndim == 1:
                out[f"{f.name} [{unit}]"] = value
            elif f.name.startswith("element_"):
                for name, row in zip(self.element_names, value, strict=True):
                    out[f"{f.name}_{name} [{unit}]"] = row
            elif f.name in _PER_WHEELSET:
                for j, row in enumerate(value):
                    out[f"{f.name}_wheelset{j + 1} [{unit}]"] = row
            elif f.name == "carbody_modes":
                for name, row in zip(self.mode_names, value, strict=True):
                    if name == "bending":
                        continue  # the "bending [m]" column already
                    out[f"carbody_mode_{name.replace(' ', '_')} [{unit}]"] = row
            elif f.name == "acceleration_floor":
                for label, row in zip(self._floor_labels(), value, strict=True):
                    out[f"acceleration_floor_{label} [{unit}]"] = row
            else:
                for side, row in zip(sides, value, strict=True):
                    out[f"{f.name}_{side} [{unit}]"] = row
        return out

    @property
    def points(self) -> tuple[str, ...]:
        """Every rated floor point: centre, front, rear, then the positions."""
        return ("centre", "front", "rear", *self._floor_labels())

    def _floor_labels(self) -> list[str]:
        from .linear.carbody import floor_label

        return [floor_label(x) for x in self.floor_positions]

    def acceleration(self, point: str) -> np.ndarray:
        """Carbody vertical acceleration at a rated point [m/s^2].

        Parameters
        ----------
        point : str
            "centre", "front" or "rear" (above the bogie pivots), or one of
            the run's floor positions by its label ("x=+4 m", :attr:`points`).
        """
        if point in ("centre", "front", "rear"):
            return getattr(self, f"acceleration_{point}")
        labels = self._floor_labels()
        if point not in labels:
            raise InputError(f"unknown carbody point {point!r}; allowed: "
                             + ", ".join(self.points))
        return self.acceleration_floor[labels.index(point)]

    def to_pandas(self):
        """The time series as a pandas DataFrame indexed by time [s].

        Columns are named "quantity [unit]", as in the CSV a run writes.
        """
        return frame(self.columns(), "time [s]")

    def after(self, t_start: float) -> VehicleResponse:
        """The same run from ``t_start`` on (to drop the run-in) [s]."""
        keep = self.time >= t_start - 1e-12
        if not np.any(keep):
            raise InputError(
                f"t_start={t_start:g} s is after the end of the run "
                f"({self.time[-1]:g} s)"
            )
        changes = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if f.name == "wheel_load_steps" and value is not None:
                step_time = self.step_wheel_load()[0]
                kept = step_time >= t_start - 1e-12
                changes[f.name] = value[..., kept]
                changes["wheel_load_steps_start"] = float(step_time[kept][0])
            elif f.name == "wheel_load_steps_start":
                continue  # with the record
            elif isinstance(value, np.ndarray):
                changes[f.name] = value[..., keep]
            else:
                changes[f.name] = value
        return VehicleResponse(**changes)

    def plot(self, ax=None, what: str = "acceleration", run_in: float = 0.0):
        """Draw one view of the run on matplotlib axes.

        Never changes matplotlib's backend: with ``ax=None`` the axes come
        from ``matplotlib.pyplot.subplots()`` (inline in a notebook).

        Parameters
        ----------
        ax : matplotlib.axes.Axes, optional
            Where to draw; new axes if omitted.
        what : str
            "acceleration" (carbody, three points), "modal" (bounce, pitch,
            bending), "hysteresis" (secondary element force against
            compression), "bogie" (bogie bounce) or "psd" (carbody
            acceleration PSDs).
        run_in : float
            Time left out at the start [s] (shaded in the time plots).

        Returns
        -------
        matplotlib.axes.Axes
        """
        from . import plots

        return plots.draw(self, ax, what, run_in)
