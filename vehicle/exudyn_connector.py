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
"""

from __future__ import annotations

from dataclasses import dataclass

import exudyn as exu
import numpy as np
from exudyn.itemInterface import CoordinateSpringDamper

__all__ = ["CommittedConnectors", "ConnectorRecord"]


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


class _Element:
    __slots__ = ("name", "law", "kernel", "constants", "state", "object_number",
                 "rows")

    def __init__(self, name, law, start_time):
        self.name = name
        self.law = law
        self.kernel = law.kernel
        self.constants = law.constants
        self.state = law.initial_state(start_time).as_tuple()
        self.object_number = None
        self.rows: list[tuple[float, ...]] = []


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
            raise ValueError(
                f"record_every={record_every!r} is invalid; allowed: an integer >= 0"
            )
        self.mbs = mbs
        self.start_time = float(start_time)
        self.record_every = int(record_every)
        self._elements: list[_Element] = []
        self._accepted = 0

    def add(self, law, marker_numbers, name: str | None = None) -> int:
        """Add a connector driven by ``law`` between two coordinate markers.

        Parameters
        ----------
        law : law object
            Return-mapping law (see module docstring).
        marker_numbers : sequence of 2 marker indices
            Coordinate markers; the compression is q(marker 1) - q(marker 0).
        name : str, optional
            Name of the connector and of its record.

        Returns
        -------
        int
            Exudyn object number of the connector.
        """
        name = name or f"element{len(self._elements)}"
        if name in self.names:
            raise ValueError(f"a hysteretic connector named {name!r} exists already")
        element = _Element(name, law, self.start_time)
        kernel, constants = element.kernel, element.constants

        def spring_force(mbs, t, item_number, displacement, velocity, *unused):
            return kernel(constants, element.state, displacement, t)[0]

        element.object_number = self.mbs.AddObject(
            CoordinateSpringDamper(
                name=element.name,
                markerNumbers=list(marker_numbers),
                springForceUserFunction=spring_force,
            )
        )
        self._elements.append(element)
        return element.object_number

    def install(self, chain=None) -> None:
        """Set the system's post-step function that commits every element.

        Parameters
        ----------
        chain : callable, optional
            ``chain(mbs, t) -> bool`` run after the commit; its return value
            is returned to Exudyn (False stops the simulation).
        """
        displacement = exu.OutputVariableType.Displacement
        elements = self._elements
        get_output = self.mbs.GetObjectOutput

        def post_step(mbs, t):
            self._accepted += 1
            record = self.record_every and self._accepted % self.record_every == 0
            for element in elements:
                z = get_output(element.object_number, displacement)
                out = element.kernel(element.constants, element.state, z, t)
                element.state = out[-1]
                if record:
                    element.rows.append((t, z, *out[:-1]))
            return True if chain is None else chain(mbs, t)

        self.mbs.SetPostStepUserFunction(post_step)

    @property
    def names(self) -> list[str]:
        """Names of the connectors, in the order they were added."""
        return [e.name for e in self._elements]

    def state(self, name: str):
        """Committed state tuple of the named element (see the law's state)."""
        return self._element(name).state

    def record(self, name: str) -> ConnectorRecord:
        """Committed history of the named element."""
        element = self._element(name)
        component_names = getattr(element.law, "component_names", ())
        rows = np.array(element.rows, dtype=float).reshape(-1, 3 + len(component_names))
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
