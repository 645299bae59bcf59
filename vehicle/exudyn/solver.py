"""Exudyn solver settings and the solve call shared by the coach and the rig.

Both solve with Exudyn's implicit generalized-alpha integrator at a fixed
step, a dense linear solver (a handful of coordinates), no solution file and
Exudyn's console output off.
"""

from __future__ import annotations

import exudyn as exu

from ... import interrupts
from ...errors import InputError

__all__ = ["NEWTON_TOLERANCE", "solver_settings", "solve", "SegmentedSolve",
           "release"]

#: Relative Newton tolerance of the coach runs. Exudyn's default is 1e-8;
#: 1e-6 is 9 % faster at 4 ms and leaves the acceleration rms unchanged to
#: five digits (measured against the convergence test's reference), far below
#: the 0.5 % time-step error.
NEWTON_TOLERANCE = 1e-6


def solver_settings(steps: int, end_time: float, spectral_radius: float = 0.9,
                    newton: str = "modified", sensor_period: float | None = None,
                    relative_tolerance: float | None = None,
                    adaptive_step: bool = True) -> exu.SimulationSettings:
    """Generalized-alpha settings at a fixed nominal step.

    Parameters
    ----------
    steps : int
        Number of steps [-].
    end_time : float
        Simulated time [s].
    spectral_radius : float
        Spectral radius at infinity, 0 to 1 [-].
    newton : str
        "modified" (Jacobian reused, Exudyn's default) or "full".
    sensor_period : float, optional
        Sensor write period [s] (0: every step); sensors off if None.
    relative_tolerance : float, optional
        Newton relative tolerance [-]; Exudyn's default if None.
    adaptive_step : bool
        Let Exudyn reduce a step that fails to converge.
    """
    if newton not in ("modified", "full"):
        raise InputError(f"newton={newton!r} is invalid; allowed: modified, full")
    if not 0 <= spectral_radius <= 1:
        raise InputError(f"spectral_radius={spectral_radius!r} is invalid; "
                         "allowed: 0 to 1")
    settings = exu.SimulationSettings()
    ti = settings.timeIntegration
    ti.numberOfSteps = int(steps)
    ti.endTime = float(end_time)
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.newton.useModifiedNewton = newton == "modified"
    if relative_tolerance is not None:
        ti.newton.relativeTolerance = relative_tolerance
    ti.adaptiveStep = adaptive_step
    settings.solution.file.write = False
    if sensor_period is None:
        settings.solution.sensors.active = False
    else:
        settings.solution.sensors.writePeriod = sensor_period
    settings.linearSolver.solverType = exu.LinearSolverType.EXUdense
    return settings


def solve(mbs, settings) -> float | None:
    """Solve the assembled system dynamically.

    Exudyn warns that user functions allocate memory every step and prints
    its progress; that is known and measured (benchmarks/), not news for
    every run, so both are silenced for the call. Ctrl-C stops the solver at
    the end of a step (:mod:`railride.interrupts`; the post-step hook must
    return ``not interrupts.stop_now()``).

    Returns
    -------
    float or None
        None if Exudyn finished (or a post-step hook stopped it); else the
        simulated time at which the solver failed [s].

    Raises
    ------
    KeyboardInterrupt
        If Ctrl-C stopped the solver.
    """
    with _Quiet(), interrupts.solving():
        try:
            ok = mbs.SolveDynamic(
                settings, solverType=exu.DynamicSolverType.GeneralizedAlpha)
        except RuntimeError:  # exudyn.ExudynError: "SolveDynamic terminated"
            ok = False
    return None if ok else float(mbs.systemData.GetTime())


class SegmentedSolve:
    """One generalized-alpha solve advanced segment by segment.

    The solver is initialised once for the whole run and
    :meth:`advance` solves up to a segment's end time, so every segment
    continues from the exact state of the previous one: coordinates,
    velocities, the integrator's algorithmic accelerations and the
    hysteretic elements' committed states (which live in the post-step hook,
    :mod:`.connector`). The one difference from a single solve is that the
    modified Newton method recomputes its Jacobian at the start of every
    segment, so a step there converges to the same solution by other
    iterates: the results agree within the Newton tolerance, not to the bit
    (with ``newton="full"`` to round-off). Exudyn calls the post-step
    function once more at the start of every segment; the hooks ignore a
    time they have seen.

    Use as a context manager; :meth:`advance` has :func:`solve`'s return
    value, warnings silenced and Ctrl-C handling.
    """

    def __init__(self, mbs, settings) -> None:
        self.mbs = mbs
        self.settings = settings
        self.solver = exu.MainSolverImplicitSecondOrder()
        self._open = False

    def __enter__(self) -> SegmentedSolve:
        with _Quiet():
            self.solver.InitializeSolver(self.mbs, self.settings)
        self._open = True
        return self

    def __exit__(self, *exc) -> None:
        if self._open:
            with _Quiet():
                self.solver.FinalizeSolver(self.mbs, self.settings)
            self._open = False

    def empty_sensors(self) -> None:
        """Empty the sensors' stored values (Exudyn's output initialisation)."""
        with _Quiet():
            self.solver.InitializeSolverOutput(self.mbs, self.settings)

    def advance(self, end_time: float) -> float | None:
        """Solve on to ``end_time`` [s]; None, or the time the solver failed at."""
        it = self.solver.it
        it.endTime = float(end_time)
        with _Quiet(), interrupts.solving():
            try:
                ok = self.solver.SolveSteps(self.mbs, self.settings)
            except RuntimeError:
                ok = False
        it.startTime = it.currentTime
        return None if ok else float(self.mbs.systemData.GetTime())



class _Quiet:
    """Exudyn's warnings and console output off for a call (see :func:`solve`)."""

    def __enter__(self):
        self.previous = exu.config.suppressWarnings
        exu.config.suppressWarnings = True
        exu.SetWriteToConsole(False)

    def __exit__(self, *exc):
        exu.SetWriteToConsole(True)
        exu.config.suppressWarnings = self.previous


def release(system) -> None:
    """Free a solved system container and everything it holds.

    Exudyn's items hold their Python user functions and the post-step hook,
    and those closures hold the system: a reference cycle through C++ that
    Python's garbage collector cannot see. Without this every run kept its
    whole model (measured: 7.4 MiB per 1.5 km run at 4 ms, without bound);
    with it the memory of repeated runs stays flat. Call it once the
    results have been read out.
    """
    system.Reset()
