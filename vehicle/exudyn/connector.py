"""Hysteretic force laws as Exudyn connectors, with state committed per step.

A law "of this kind" is a return mapping: an object with

- ``constants``: a tuple of floats handed to the kernel,
- ``initial_state(t)``: a state with ``as_tuple()``,
- ``kernel(constants, state, z, t)`` returning ``(force, *components,
  new_state)``; pure, so it may be evaluated any number of times.

:class:`CommittedConnectors` turns each law into an
``ObjectConnectorCoordinateSpringDamper`` whose spring-force user function
evaluates the kernel for the solver's trial displacement against the
committed state, and installs one post-step hook that commits every element's
state once per accepted step (Exudyn calls the post-step function after a
step has been accepted; Newton iterations, numerical Jacobians, discontinuous
iterations and rejected attempts only ever evaluate trials). The hook can
record the committed compressions and forces: the in-vehicle hysteresis loops.

The connector's displacement is ``q_m1 - q_m0`` of its two coordinate
markers; it is the element's compression z, and the connector force acts
against it, as a compressed spring pushes its ends apart.

With ``symbolic=True`` the same kernel is recorded once as an Exudyn symbolic
expression (:data:`SYMBOLIC_MATH` backend) and evaluated in C++ for every
trial; the committed state lives in a named symbolic vector that the
post-step hook refreshes. The float kernel still commits the state, so both
paths run one piece of code; a test holds them to identical forces.
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import CoordinateSpringDamper

from ...errors import InputError

__all__ = ["CommittedConnectors", "ConnectorRecord", "SYMBOLIC_MATH",
           "coordinate_indices"]

_esym = exu.symbolic


def _real(x):
    return x if isinstance(x, _esym.Real) else _esym.Real(float(x))


class _SymbolicMath:
    """Exudyn symbolic backend of a kernel (see :data:`railride.suspension.FLOAT_MATH`).

    A plain Python ``if`` would be evaluated once while recording and fix one
    branch for ever; ``where`` records the branch as ``IfThenElse``.
    """

    @staticmethod
    def where(condition, if_true, if_false):
        return _esym.IfThenElse(condition, _real(if_true), _real(if_false))

    sign = staticmethod(_esym.sign)
    abs = staticmethod(_esym.abs)
    sqrt = staticmethod(_esym.sqrt)

    @staticmethod
    def one_minus_exp(x):
        return 1.0 - _esym.exp(-x)


#: Exudyn symbolic backend for kernels written against the float backend.
SYMBOLIC_MATH = _SymbolicMath()


@dataclass(frozen=True)
class ConnectorRecord:
    """Committed history of one hysteretic connector.

    Attributes
    ----------
    name : str
        Name given when the connector was added.
    time : numpy.ndarray
        Times of the accepted steps [s].
    z : numpy.ndarray
        Committed compression [m].
    force : numpy.ndarray
        Total force [N].
    components : dict[str, numpy.ndarray]
        Component forces by name (for the mix element: elastic, viscous,
        friction) [N].
    """

    name: str
    time: np.ndarray
    z: np.ndarray
    force: np.ndarray
    components: dict[str, np.ndarray]

    def to_pandas(self):
        """The committed history as a DataFrame indexed by time [s]."""
        from ...frames import frame

        return frame({"time [s]": self.time, "z [m]": self.z, "force [N]": self.force,
                      **{f"{n} [N]": v for n, v in self.components.items()}},
                     "time [s]")


class _Branch:
    """Committed state shared by identical elements between the same markers.

    Two elements with the same law constants between the same two markers
    always see the same compression, so they always hold the same state;
    the state is committed once for all of them.
    """

    __slots__ = ("law", "kernel", "constants", "state", "rows", "reader",
                 "symbolic_state")

    def __init__(self, law, start_time):
        self.law = law
        self.kernel = law.kernel
        self.constants = law.constants
        self.state = law.initial_state(start_time).as_tuple()
        self.rows: list[tuple[float, ...]] = []
        self.reader = None  # object number the compression is read from
        self.symbolic_state = None  # named symbolic vector (symbolic path)


class _Element:
    __slots__ = ("name", "branch", "object_number", "symbolic_function")

    def __init__(self, name, branch):
        self.name = name
        self.branch = branch
        self.object_number = None
        self.symbolic_function = None  # kept alive: it owns the expression


class CommittedConnectors:
    """Hysteretic connectors of one Exudyn system and their commit hook.

    Parameters
    ----------
    mbs : exudyn.MainSystem
        The system the connectors belong to.
    start_time : float
        Simulation start time; the committed state starts there [s].
    record_every : int
        Record the committed values every this many accepted steps (0: do not
        record) [-].

    Notes
    -----
    A system has one post-step user function; :meth:`install` sets it. Call
    :meth:`install` after adding all connectors and before solving; a
    ``chain`` function given to :meth:`install` runs after the commit.
    """

    def __init__(self, mbs, start_time: float = 0.0, record_every: int = 1) -> None:
        if int(record_every) != record_every or record_every < 0:
            raise InputError(
                f"record_every={record_every!r} is invalid; allowed: an integer >= 0"
            )
        self.mbs = mbs
        self.start_time = float(start_time)
        self.record_every = int(record_every)
        self._elements: list[_Element] = []
        self._branches: dict[tuple, _Branch] = {}
        self._accepted = 0

    def add(self, law, marker_numbers, name: str | list[str] | None = None,
            symbolic: bool = False) -> int:
        """Add a connector driven by ``law`` between two coordinate markers.

        Parameters
        ----------
        law : law object
            Return-mapping law (see module docstring).
        marker_numbers : sequence of 2 marker indices
            Coordinate markers; the compression is q(marker 1) - q(marker 0).
        name : str or list of str, optional
            Name of the element and of its record; a list of n names makes one
            connector stand for n identical elements in parallel (n times the
            force, one evaluation), each name with the element's own record.
        symbolic : bool
            Evaluate the law as an Exudyn symbolic user function (C++) instead
            of calling Python for every trial.

        Returns
        -------
        int
            Exudyn object number of the connector.
        """
        names = [name] if isinstance(name, str) else list(
            name or [f"element{len(self._elements)}"])
        for n in names:
            if n in self.names or names.count(n) > 1:
                raise InputError(f"a hysteretic connector named {n!r} exists already")
        key = (law.kernel, tuple(law.constants), tuple(marker_numbers), symbolic)
        branch = self._branches.get(key)
        if branch is None:
            branch = self._branches[key] = _Branch(law, self.start_time)
        elements = [_Element(n, branch) for n in names]
        kernel, constants, copies = branch.kernel, branch.constants, float(len(names))

        def spring_force(mbs, t, item_number, displacement, velocity, *unused):
            return copies * kernel(constants, branch.state, displacement, t)[0]

        number = self.mbs.AddObject(
            CoordinateSpringDamper(
                name="+".join(names),
                markerNumbers=list(marker_numbers),
                springForceUserFunction=0 if symbolic else spring_force,
            )
        )
        for element in elements:
            element.object_number = number
        if branch.reader is None:
            branch.reader = number
        if symbolic:
            self._make_symbolic(elements[0], copies)
        self._elements += elements
        return number

    def _make_symbolic(self, element: _Element, copies: float) -> None:
        branch = element.branch
        if branch.symbolic_state is None:
            # Exudyn's named symbolic vectors crash beyond 7 entries; a mix
            # element's state has exactly 7.
            branch.symbolic_state = _esym.Vector(
                f"state_{element.name}_{id(self)}", list(branch.state))
        state, kernel, constants = (branch.symbolic_state, branch.kernel,
                                    branch.constants)
        size = len(branch.state)

        def spring_force(mbs, t, itemNumber, displacement, velocity, stiffness,
                         damping, offset):
            components = [state[i] for i in range(size)]
            force = kernel(constants, components, displacement, t, SYMBOLIC_MATH)[0]
            return force if copies == 1 else copies * force

        function = CreateSymbolicUserFunction(self.mbs, spring_force,
                                              "springForceUserFunction",
                                              element.object_number)
        self.mbs.SetObjectParameter(element.object_number, "springForceUserFunction",
                                    function)
        element.symbolic_function = function

    def install(self, chain=None) -> None:
        """Set the system's post-step function that commits every element.

        Parameters
        ----------
        chain : callable, optional
            ``chain(mbs, t) -> bool`` run after the commit; its return value
            is returned to Exudyn (False stops the simulation).
        """
        branches = list(self._branches.values())
        # The compression from the system coordinates in one call (cheaper than
        # one GetObjectOutput per connector): z = q[i1] - q[i0].
        coordinates = self.mbs.systemData.GetODE2Coordinates
        indices = []  # filled at the first call, once the system is assembled

        last = [-np.inf]  # time of the last commit

        def post_step(mbs, t):
            if t <= last[0]:  # a solve continuing a run calls it again at its start
                return True if chain is None else chain(mbs, t)
            last[0] = t
            # the first call commits the start (step 0); the output times are
            # the steps whose index is a multiple of record_every
            record = self.record_every and self._accepted % self.record_every == 0
            self._accepted += 1
            q = coordinates().tolist()
            if not indices:
                ground = len(q)  # index of the appended zero
                indices.extend(
                    tuple(ground if i is None else i for i in
                          coordinate_indices(self.mbs, b.reader)) for b in branches)
            q.append(0.0)
            for branch, (i0, i1) in zip(branches, indices, strict=True):
                z = q[i1] - q[i0]
                out = branch.kernel(branch.constants, branch.state, z, t)
                branch.state = out[-1]
                if branch.symbolic_state is not None:
                    branch.symbolic_state.SetVector(branch.state)
                if record:
                    branch.rows.append((t, z, *out[:-1]))
            return True if chain is None else chain(mbs, t)

        self.mbs.SetPostStepUserFunction(post_step)

    @property
    def names(self) -> list[str]:
        """Names of the connectors, in the order they were added."""
        return [e.name for e in self._elements]

    def state(self, name: str):
        """Committed state tuple of the named element (see the law's state)."""
        return self._element(name).branch.state

    def clear_records(self) -> None:
        """Forget the recorded history (a segmented run keeps one segment's)."""
        for branch in self._branches.values():
            branch.rows.clear()

    def record(self, name: str) -> ConnectorRecord:
        """Committed history of the named element (since the last clear)."""
        element = self._element(name)
        branch = element.branch
        component_names = getattr(branch.law, "component_names", ())
        rows = np.array(branch.rows, dtype=float).reshape(-1, 3 + len(component_names))
        return ConnectorRecord(
            element.name,
            rows[:, 0].copy(),
            rows[:, 1].copy(),
            rows[:, 2].copy(),
            {n: rows[:, 3 + i].copy() for i, n in enumerate(component_names)},
        )

    def _element(self, name: str) -> _Element:
        for element in self._elements:
            if element.name == name:
                return element
        raise KeyError(
            f"no hysteretic connector named {name!r}; known: {', '.join(self.names)}"
        )


def coordinate_indices(mbs, object_number: int) -> tuple:
    """Global ODE2 indices of a connector's two coordinate markers.

    None for a marker on a node without ODE2 coordinates (ground).
    """
    out = []
    for marker in mbs.GetObject(object_number)["markerNumbers"]:
        data = mbs.GetMarker(marker)
        node = data["nodeNumber"]
        if mbs.GetNode(node)["nodeType"] == "PointGround":
            out.append(None)
        else:
            out.append(mbs.GetNodeODE2Index(node) + data["coordinate"])
    return tuple(out)
