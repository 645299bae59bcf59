"""The rail input of the coach's bogies as Exudyn force user functions.

The wheelsets are massless and follow the rail, so the rail heights and
velocities under a bogie's two wheelsets enter its equations as a
generalised force, B_k r(t) + B_c r'(t) (:class:`.BogieMatrices`). It depends on
time only and is precomputed for every step of the segment being solved
(:func:`rail_force_table`, :class:`StepTable`); two ways read it during the solve:

- :class:`SymbolicRail` (default): symbolic user functions evaluated in C++
  read a named vector that the post-step hook refreshes, so no Python runs
  inside the Newton iterations;
- :func:`python_rail_functions`: plain Python user functions (the
  reference path the symbolic one is tested against).
"""

from __future__ import annotations

import exudyn as exu
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction

__all__ = ["track_positions", "rail_force_table", "python_rail_functions",
           "StepTable", "SymbolicRail"]


def track_positions(wheelset_positions, speed: float, t) -> np.ndarray:
    """Track position of each wheelset at times ``t``, shape (len(t), 4) [m].

    The leading wheelset starts at the start of the profile; the others
    follow on the flat track before it (zero height).

    Parameters
    ----------
    wheelset_positions : sequence of float
        Positions ahead of the carbody centre, leading first [m].
    speed : float
        Running speed [m/s].
    t : float or array_like
        Times [s].
    """
    x = np.asarray(wheelset_positions, dtype=float)
    return speed * np.atleast_1d(t)[:, None] + (x - x[0])[None, :]


def rail_force_table(bogie, profile, positions, speed: float) -> np.ndarray:
    """Generalised rail force on one bogie at each row of ``positions``.

    Parameters
    ----------
    bogie : BogieMatrices
        The bogie's rail input matrices.
    profile : TrackProfile
        The rail.
    positions : numpy.ndarray
        Track positions of the bogie's two wheelsets, shape (n, 2) [m].
    speed : float
        Running speed: the rail velocity is speed x slope [m/s].

    Returns
    -------
    numpy.ndarray
        Shape (n, 2): force [N] and moment [N m] on the bogie.
    """
    return (profile.at(positions) @ bogie.input_stiffness.T
            + (speed * profile.slope(positions)) @ bogie.input_damping.T)


def python_rail_functions(table: StepTable, fallback):
    """Force and (zero) Jacobian Python user functions of a bogie's rail input.

    The force depends on time only; it reads the precomputed generalised
    forces of ``table`` (the rows of the current segment, one per step) at
    the step times and calls ``fallback(t)`` for the force elsewhere. The
    zero Jacobian spares Exudyn a numerical differentiation of a function
    that does not depend on the coordinates.
    """
    time_step = table.time_step
    zero_jacobian = np.zeros((2, 2))

    def force(mbs, t, item_number, q, q_t):
        n = int(round(t / time_step))
        if abs(t - n * time_step) <= 1e-7 * time_step and table.holds(n):
            return table.row(n)
        return fallback(t)

    def jacobian(mbs, t, item_number, q, q_t, f_ode2, f_ode2_t):
        return zero_jacobian

    return {"forceUserFunction": force, "jacobianUserFunction": jacobian}


class StepTable:
    """Per-step input values of the current segment of a run.

    A run is solved in segments (:func:`~.simulation.simulate_segments`);
    ``rows(first, last)`` computes the input of steps ``first`` to ``last``
    and :meth:`load` keeps only the current segment's, so the memory is
    bounded by the segment, not the run. With ``symbolic=True`` the values
    live in one named symbolic vector: the post-step hook after step n loads
    the values of step n + 1 (Exudyn calls it once before the first step of
    every solve), so symbolic user functions read the input of the step
    being solved and no Python runs inside the Newton iterations. This needs
    fixed steps: the solver's adaptive step reduction is switched off, and a
    failing step stops the run with an error instead of silently using the
    wrong input.

    Parameters
    ----------
    rows : callable
        ``rows(first, last)`` -> array of shape (last - first + 1, columns);
        at most 7 columns with ``symbolic`` (Exudyn's named symbolic vectors
        crash beyond 7 entries).
    time_step : float
        The fixed step [s].
    tag : str
        Name of the symbolic vector, unique in the process.
    symbolic : bool
        Keep the values of the step being solved in a symbolic vector.
    """

    def __init__(self, rows, time_step: float, tag: str, symbolic: bool = True) -> None:
        self.compute = rows
        self.time_step = time_step
        self.first = 0
        self.rows: list[list[float]] = []
        self.load(0, 0)
        if symbolic and len(self.rows[0]) > 7:  # pragma: no cover - a bug
            raise ValueError("a step table holds at most 7 values per step")
        self.vector = exu.symbolic.Vector(tag, self.rows[0]) if symbolic else None

    def load(self, first: int, last: int) -> None:
        """Compute and keep the rows of steps ``first`` to ``last``."""
        # rows as Python lists: SetVector takes them without conversion
        self.rows = np.asarray(self.compute(first, last), dtype=float).tolist()
        self.first = first

    def holds(self, n: int) -> bool:
        """Whether step ``n`` is in the loaded segment."""
        return 0 <= n - self.first < len(self.rows)

    def row(self, n: int) -> list[float]:
        """The values of step ``n``, the last loaded row beyond the segment."""
        return self.rows[min(max(n - self.first, 0), len(self.rows) - 1)]

    def advance(self, t: float) -> None:
        """Load the input of the step after the one ending at ``t`` [s]."""
        # every step of a run: inline what row() does
        i = int(t / self.time_step + 1.5) - self.first
        rows = self.rows
        self.vector.SetVector(rows[i] if i < len(rows) else rows[-1])


class SymbolicRail(StepTable):
    """The bogies' rail input as symbolic user functions reading a step table.

    One named vector holds the generalised rail forces of every bogie (see
    :class:`StepTable`); ``tables`` pairs each bogie's object with its rows
    function.
    """

    def __init__(self, mbs, tables, time_step, tag):
        super().__init__(lambda first, last: np.hstack(
            [rows(first, last) for _, rows in tables]), time_step, tag)
        self.functions = []
        vector = self.vector
        width = len(self.rows[0]) // len(tables)

        def reader(columns):
            def force(mbs, t, itemNumber, q, q_t):
                return [vector[i] for i in columns]
            return force

        for k, (object_number, _) in enumerate(tables):
            columns = range(k * width, (k + 1) * width)
            function = CreateSymbolicUserFunction(mbs, reader(columns),
                                                  "forceUserFunction", object_number)
            mbs.SetObjectParameter(object_number, "forceUserFunction", function)
            zero = np.zeros((width, width))

            def jacobian(mbs, t, item_number, q, q_t, f_ode2, f_ode2_t, zero=zero):
                return zero

            mbs.SetObjectParameter(object_number, "jacobianUserFunction", jacobian)
            self.functions.append(function)  # kept alive: owns the expression
