"""The time response of a coach run: carbody, bogies, secondary elements."""

from __future__ import annotations

from dataclasses import dataclass, fields

import numpy as np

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
}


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
        First symmetric bending modal coordinate (mode shape 2 at the ends)
        [m].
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
        Rail height under each wheelset, leading first, shape (4, n) [m].
    speed : float
        Running speed [m/s].
    time_step : float
        Integration step [s].
    variant : str
        Secondary suspension variant.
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
            if not isinstance(value, np.ndarray):
                continue
            unit = RESPONSE_UNITS[f.name]
            if value.ndim == 1:
                out[f"{f.name} [{unit}]"] = value
            elif f.name.startswith("element_"):
                for name, row in zip(self.element_names, value, strict=True):
                    out[f"{f.name}_{name} [{unit}]"] = row
            elif f.name == "rail":
                for j, row in enumerate(value):
                    out[f"rail_wheelset{j + 1} [{unit}]"] = row
            else:
                for side, row in zip(sides, value, strict=True):
                    out[f"{f.name}_{side} [{unit}]"] = row
        return out

    def to_pandas(self):
        """The time series as a pandas DataFrame indexed by time [s].

        Raises
        ------
        ImportError
            If pandas is not installed (``pip install pandas``).
        """
        try:
            import pandas as pd
        except ImportError as error:  # pragma: no cover - depends on the env
            raise ImportError("to_pandas() needs pandas: pip install pandas") from error
        columns = self.columns()
        frame = pd.DataFrame(columns)
        return frame.set_index("time [s]")

    def after(self, t_start: float) -> VehicleResponse:
        """The same run from ``t_start`` on (to drop the run-in) [s]."""
        keep = self.time >= t_start - 1e-12
        if not np.any(keep):
            raise ValueError(
                f"t_start={t_start:g} s is after the end of the run "
                f"({self.time[-1]:g} s)"
            )
        changes = {}
        for f in fields(self):
            value = getattr(self, f.name)
            if isinstance(value, np.ndarray):
                changes[f.name] = value[..., keep]
            else:
                changes[f.name] = value
        return VehicleResponse(**changes)

    def plot(self, path=None):
        """Accelerations, modal coordinates and hysteresis loops in one figure.

        Parameters
        ----------
        path : str or pathlib.Path, optional
            Save the figure as PNG there (and close it); else return it.
        """
        import matplotlib

        if path is not None:
            matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        fig, axes = plt.subplots(2, 2, figsize=(11, 7))
        ax = axes[0, 0]
        for name, label in (("acceleration_front", "above front pivot"),
                            ("acceleration_centre", "centre"),
                            ("acceleration_rear", "above rear pivot")):
            ax.plot(self.time, getattr(self, name), lw=0.8, label=label)
        ax.set_xlabel("time [s]")
        ax.set_ylabel("carbody acceleration [m/s$^2$]")
        ax.legend(fontsize=8)
        ax = axes[0, 1]
        ax.plot(self.time, self.bounce * 1e3, lw=0.8, label="bounce [mm]")
        ax.plot(self.time, self.pitch * 1e3, lw=0.8,
                label="pitch [mrad]")
        ax.plot(self.time, self.bending * 1e3, lw=0.8, label="bending [mm]")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("carbody modal coordinates")
        ax.legend(fontsize=8)
        ax = axes[1, 0]
        for name, z, f in zip(self.element_names, self.element_compression,
                              self.element_force, strict=True):
            ax.plot(z * 1e3, f / 1e3, lw=0.6, label=name)
        ax.set_xlabel("element compression [mm]")
        ax.set_ylabel("element force [kN]")
        ax.set_title("secondary elements in the vehicle")
        ax.legend(fontsize=7)
        ax = axes[1, 1]
        ax.plot(self.time, self.bogie_bounce[0] * 1e3, lw=0.8, label="front bogie")
        ax.plot(self.time, self.bogie_bounce[1] * 1e3, lw=0.8, label="rear bogie")
        ax.set_xlabel("time [s]")
        ax.set_ylabel("bogie bounce [mm]")
        ax.legend(fontsize=8)
        fig.suptitle(f"coach response, {self.variant} secondary, "
                     f"{self.speed * 3.6:.0f} km/h")
        fig.tight_layout()
        if path is None:
            return fig
        fig.savefig(path, dpi=110)
        plt.close(fig)
        return None
