"""The mix element on a component rig inside Exudyn's implicit integrator.

One end of the element is fixed to ground, the other is a node whose
coordinate is prescribed as z = z_o sin(wt) by a coordinate constraint; the
element is a :class:`~railride.vehicle.exudyn.connector.CommittedConnectors`
connector,
so its force is the same law as everywhere else, evaluated for Exudyn's trial
displacements and committed once per accepted generalized-alpha step. The
cycles are measured by :func:`railride.suspension.rig.measure_cycle`, as on the numpy
rig; agreement with the closed form shows the state handling is right.
"""

from __future__ import annotations

import math
import numbers

import exudyn as exu
import numpy as np
from exudyn.itemInterface import (
    CoordinateConstraint,
    MarkerNodeCoordinate,
    NodeGenericODE2,
    NodePointGround,
    ObjectGenericODE2,
)

from ... import interrupts
from ...errors import InputError, InputTypeError, SimulationError
from ...suspension import COMPONENT_NAMES, MixElementLaw, MixElementParameters
from ...suspension.rig import (
    CycleLoop,
    RigResult,
    check_rig_input,
    measure_cycle,
    stabilised,
)
from .connector import CommittedConnectors, ConnectorRecord
from .solver import release, solve, solver_settings

__all__ = ["run_exudyn_rig", "last_cycle"]


def last_cycle(record: ConnectorRecord, period: float) -> CycleLoop:
    """The last full period of a committed record as a closed loop.

    Samples from ``t_end - period`` to ``t_end``; if no step ended exactly at
    ``t_end - period`` (after a rejected step the grid shifts), the first
    sample is interpolated linearly there, which closes the loop.

    Parameters
    ----------
    record : ConnectorRecord
        Committed history.
    period : float
        Excitation period [s].
    """
    t = record.time
    # Exudyn may report the start time twice (initial and first post-step).
    keep = np.concatenate([[True], np.diff(t) > 0])
    t = t[keep]
    series = [record.z[keep], record.force[keep]] + [
        record.components[name][keep] for name in COMPONENT_NAMES
    ]
    t_start = t[-1] - period
    if t_start < t[0] - 1e-12 * period:
        raise InputError(f"the record is shorter than one period ({period} s)")
    i = int(np.searchsorted(t, t_start - 1e-9 * period))
    if abs(t[i] - t_start) <= 1e-9 * period:
        return CycleLoop(t[i:], *(s[i:] for s in series))
    w = (t_start - t[i - 1]) / (t[i] - t[i - 1])
    first = [s[i - 1] + w * (s[i] - s[i - 1]) for s in series]
    return CycleLoop(
        np.concatenate([[t_start], t[i:]]),
        *(np.concatenate([[f], s[i:]]) for f, s in zip(first, series, strict=True)),
    )


def run_exudyn_rig(
    parameters: MixElementParameters,
    amplitude: float,
    frequency: float,
    steps_per_cycle: int = 500,
    max_cycles: int = 200,
    tolerance: float = 1e-9,
    full_newton: bool = False,
    spectral_radius: float = 0.9,
    post_newton=None,
    keep: dict | None = None,
    symbolic: bool = False,
) -> RigResult:
    """Drive the element in Exudyn (generalized-alpha) until stabilised.

    Parameters
    ----------
    parameters : MixElementParameters
        Element parameters.
    amplitude : float
        Displacement amplitude z_o > 0 [m].
    frequency : float
        Excitation frequency > 0 [Hz].
    steps_per_cycle : int
        Nominal time steps per period, >= 16 [-].
    max_cycles : int
        Give up after this many cycles [-].
    tolerance : float
        Stabilised when S and D of two consecutive cycles differ by less than
        this, relative [-].
    full_newton : bool
        Use full Newton (Jacobian every iteration) instead of Exudyn's
        modified Newton [-].
    spectral_radius : float
        Generalized-alpha spectral radius at infinity, in [0, 1] [-].
    post_newton : callable, optional
        ``post_newton(mbs, t) -> [error, recommended_step]``, installed as
        Exudyn's post-Newton function; tests use it to force repeated and
        rejected steps.
    keep : dict, optional
        If given, receives the run's ``CommittedConnectors`` under
        "connectors" (the committed history of the element).
    symbolic : bool
        Evaluate the law as an Exudyn symbolic user function.

    Returns
    -------
    RigResult
        Measures and loops of the last cycle (``method="exudyn"``).

    Raises
    ------
    InputError
        For amplitude or frequency <= 0, or a steps_per_cycle, max_cycles or
        tolerance out of range (:func:`~railride.suspension.rig.check_rig_input`),
        a spectral_radius outside 0 to 1; ``InputTypeError`` for a
        spectral_radius that is not a number or a post_newton that is not a
        function.
    SimulationError
        If the solver fails or the cycle has not stabilised in ``max_cycles``.
    """
    z_o, f, steps_per_cycle = check_rig_input(amplitude, frequency, steps_per_cycle,
                                              max_cycles, tolerance)
    if isinstance(spectral_radius, bool) or not isinstance(spectral_radius,
                                                            numbers.Real):
        raise InputTypeError(f"spectral_radius is a {type(spectral_radius).__name__}; "
                             "allowed: a number from 0 to 1")
    if not 0.0 <= spectral_radius <= 1.0:
        raise InputError(
            f"spectral_radius={float(spectral_radius):g} is invalid; allowed: 0 to 1"
        )
    if post_newton is not None and not callable(post_newton):
        raise InputTypeError(f"post_newton is a {type(post_newton).__name__}; "
                             "allowed: a function (mbs, t) -> [error, "
                             "recommended_step], or None")
    period = 1.0 / f
    system, mbs, connectors = _build_rig(parameters, z_o, f, symbolic)
    try:
        if keep is not None:
            keep["connectors"] = connectors
        cycles = _CycleWatch(connectors, z_o, period, tolerance)
        connectors.install(chain=cycles.check)
        if post_newton is not None:
            mbs.SetPostNewtonUserFunction(post_newton)
        mbs.Assemble()
        settings = solver_settings(int(max_cycles * steps_per_cycle),
                                   max_cycles * period, spectral_radius,
                                   "full" if full_newton else "modified")
        failed_at = solve(mbs, settings)
    finally:
        release(system)
    if cycles.measures is None or not cycles.stable:
        reason = ("the cycle did not stabilise" if failed_at is None else
                  f"the solver failed at t = {failed_at:g} s")
        raise SimulationError(
            f"Exudyn rig at z_o={z_o:g} m, f={f:g} Hz: {reason} within "
            f"{max_cycles} cycles; try more steps_per_cycle or max_cycles"
        )
    return RigResult.from_measures("exudyn", z_o, f, period / steps_per_cycle,
                                   cycles.measures, cycles.loop, cycles.history)


def _build_rig(parameters, amplitude, frequency, symbolic):
    """The rig's system container, its system, and the element's connectors."""
    omega = 2.0 * math.pi * frequency
    system = exu.SystemContainer()
    mbs = system.AddSystem()
    ground = mbs.AddNode(NodePointGround())
    driven = mbs.AddNode(
        NodeGenericODE2(
            referenceCoordinates=[0.0],
            initialCoordinates=[0.0],
            initialCoordinates_t=[0.0],
            numberOfODE2Coordinates=1,
        )
    )
    # A unit mass keeps the mass matrix regular; the constraint prescribes
    # the coordinate, so the element force does not depend on it.
    mbs.AddObject(ObjectGenericODE2(nodeNumbers=[driven], massMatrix=np.eye(1)))
    m_ground = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=ground, coordinate=0))
    m_driven = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=driven, coordinate=0))

    def imposed(mbs, t, item_number, offset):
        return amplitude * math.sin(omega * t)

    mbs.AddObject(
        CoordinateConstraint(
            markerNumbers=[m_ground, m_driven], offsetUserFunction=imposed
        )
    )
    connectors = CommittedConnectors(mbs)
    connectors.add(MixElementLaw(parameters), [m_ground, m_driven], "element",
                   symbolic=symbolic)
    return system, mbs, connectors


class _CycleWatch:
    """Measures each completed cycle after the commit; stops once stable."""

    def __init__(self, connectors, amplitude, period, tolerance):
        self.connectors = connectors
        self.amplitude = amplitude
        self.period = period
        self.tolerance = tolerance
        self.history: list[tuple[float, float]] = []
        self.measures = None
        self.loop = None
        self.stable = False

    def check(self, mbs, t) -> bool:
        """Post-step chain: False stops the simulation after this step."""
        cycles_done = len(self.history) + 1
        if t < cycles_done * self.period - 1e-9 * self.period:
            return not interrupts.stop_now()
        self.loop = last_cycle(self.connectors.record("element"), self.period)
        self.measures = measure_cycle(self.loop, self.amplitude)
        self.history.append((self.measures.total.stiffness,
                             self.measures.total.damping))
        self.stable = stabilised(self.history, self.tolerance)
        return not self.stable and not interrupts.stop_now()
