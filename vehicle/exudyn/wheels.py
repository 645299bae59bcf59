"""Wheelsets with mass, the lumped track and the Hertzian contacts in Exudyn.

On the flexible track models each bogie is one ``ObjectGenericODE2`` over
its node and its two wheelsets' nodes (the bogie inertia, the wheelset
masses, the primary springs and dampers between them); each wheelset's
lumped track is an ``ObjectGenericODE2`` of its layers; each contact is a
``CoordinateSpringDamper`` between the wheelset and the rail (or the
ground) whose spring force is the Hertzian law
(:func:`~railride.vehicle.contact.contact_kernel`), evaluated as a symbolic
user function (C++) reading the irregularity under the wheelset from a
:class:`~.rail_input.StepTable`, or in Python (the reference path).

A contact that opens gives no force (Q = 0): the wheel leaves the rail, and
the solver steps on; the run counts it.
"""

from __future__ import annotations

import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    CoordinateSpringDamper,
    MarkerNodeCoordinate,
    NodePointGround,
    ObjectGenericODE2,
)

from ..contact import FLOAT, contact_kernel
from ..linear.wheel_track import bogie_block, layer_block, primary_directions
from .connector import SYMBOLIC_MATH
from .rail_input import StepTable, track_positions

__all__ = ["add_bogie_with_wheelsets", "add_track", "add_contacts",
           "wheel_irregularity", "wheel_outputs", "wheel_loads"]


def add_bogie_with_wheelsets(model, bogie: int, generic_node) -> int:
    """A bogie and its two wheelsets, the primary suspension between them."""
    mass, stiffness, damping = bogie_block(model.params, bogie,
                                           model.element_offsets[bogie])
    node = generic_node(model.mbs, 2)
    wheels = [generic_node(model.mbs, 1) for _ in range(2)]
    model.bogie_nodes.append(node)
    model.wheelset_nodes += wheels
    return model.mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=[node, *wheels], massMatrix=mass, stiffnessMatrix=stiffness,
        dampingMatrix=damping))


def add_track(model, generic_node) -> None:
    """The lumped track under each wheelset (the ``lumped`` model only)."""
    parameters = model.track.parameters
    if parameters is None:
        return
    mass, stiffness, damping = layer_block(parameters)
    for _ in range(4):
        node = generic_node(model.mbs, parameters.layers)
        model.track_nodes.append(node)
        model.mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=[node], massMatrix=mass, stiffnessMatrix=stiffness,
            dampingMatrix=damping))


def wheel_irregularity(model, times) -> np.ndarray:
    """The irregularity under each wheelset at ``times``, shape (n, 4) [m].

    The rail's profile at the wheelset's track position; wheel defects add
    their own (:mod:`railride.vehicle.track.defects`).
    """
    positions = track_positions(model.params.wheelset_positions, model.speed, times)
    heights = model.profile.at(positions)
    for defect in model.wheel_defects:
        heights = heights + defect.at(positions)
    return heights


def add_contacts(model) -> None:
    """One Hertzian contact per wheelset, wheelset (marker 0) to rail (1)."""
    mbs = model.mbs
    timing = model.timing

    def rows(first: int, last: int):
        steps = np.minimum(np.arange(first, last + 1), timing.steps)
        if model.profile is None:
            return np.zeros((steps.size, 4))
        return wheel_irregularity(model, steps * timing.time_step)

    ground = None
    if not model.track_nodes:
        ground = mbs.AddMarker(MarkerNodeCoordinate(
            nodeNumber=mbs.AddNode(NodePointGround()), coordinate=0))
    step_table = StepTable(rows, timing.time_step, f"wheels_{id(model)}",
                           symbolic=model.symbolic)
    model.step_tables.append(step_table)
    if model.symbolic:
        model.rail_inputs.append(step_table)
    for j, contact in enumerate(model.contacts):
        wheel = mbs.AddMarker(MarkerNodeCoordinate(
            nodeNumber=model.wheelset_nodes[j], coordinate=0))
        rail = ground if ground is not None else mbs.AddMarker(MarkerNodeCoordinate(
            nodeNumber=model.track_nodes[j], coordinate=0))
        number = mbs.AddObject(CoordinateSpringDamper(
            name=f"contact{j + 1}", markerNumbers=[wheel, rail]))
        model.contact_objects.append(number)
        if model.symbolic:
            _symbolic_contact(model, number, contact.constants, step_table.vector, j)
        else:
            _python_contact(model, number, contact.constants, step_table, j)


def _symbolic_contact(model, number, constants, vector, j) -> None:
    def spring_force(mbs, t, itemNumber, displacement, velocity, stiffness,
                     damping, offset):
        return contact_kernel(constants, displacement, vector[j], SYMBOLIC_MATH)

    function = CreateSymbolicUserFunction(model.mbs, spring_force,
                                          "springForceUserFunction", number)
    model.mbs.SetObjectParameter(number, "springForceUserFunction", function)
    model.user_functions.append(function)  # kept alive: it owns the expression


def _python_contact(model, number, constants, table, j) -> None:
    time_step = table.time_step

    def spring_force(mbs, t, item_number, displacement, velocity, *unused):
        return contact_kernel(constants, displacement,
                              table.row(int(round(t / time_step)))[j], FLOAT)

    model.mbs.SetObjectParameter(number, "springForceUserFunction", spring_force)


def wheel_outputs(model, time, bogies, bogie_rates, wheels=None, wheel_rates=None,
                  rails=None) -> dict:
    """Primary deflections and forces, and the wheel loads, at the output times.

    Parameters
    ----------
    model : CoachModel
        The solved model.
    time : numpy.ndarray
        Output times [s].
    bogies, bogie_rates : list of numpy.ndarray
        Each bogie's (bounce, pitch) and their rates, shape (n, 2).
    wheels, wheel_rates : numpy.ndarray, optional
        Wheelset displacements and velocities, shape (4, n) (flexible track).
    rails : numpy.ndarray, optional
        Rail (top layer) displacements under each wheelset, shape (4, n).

    Returns
    -------
    dict
        ``primary_deflection``, ``primary_force`` (4, n) and, on a flexible
        track, ``wheel_load`` (4, n, per wheel) and ``static_wheel_load``.
    """
    params = model.params
    irregularity = wheel_irregularity(model, time).T
    if wheels is None:  # massless wheelsets on the rail
        positions = track_positions(params.wheelset_positions, model.speed, time)
        wheels = irregularity
        wheel_rates = model.speed * model.profile.slope(positions).T
    deflection, rate = np.empty_like(wheels), np.empty_like(wheels)
    for bogie in range(2):
        d = primary_directions(params, bogie)
        pair = slice(2 * bogie, 2 * bogie + 2)
        local = np.vstack([bogies[bogie].T, wheels[pair]])
        local_rate = np.vstack([bogie_rates[bogie].T, wheel_rates[pair]])
        deflection[pair], rate[pair] = d @ local, d @ local_rate
    out = {"primary_deflection": deflection,
           "primary_force": params.primary_stiffness * deflection
           + params.primary_damping * rate}
    if model.contacts:
        out["wheel_load"] = wheel_loads(model, time, wheels, rails, irregularity)
        out["static_wheel_load"] = tuple(0.5 * c.static_load for c in model.contacts)
    return out


def wheel_loads(model, time, wheels, rails=None, irregularity=None) -> np.ndarray:
    """The vertical wheel-rail force Q per wheel at ``time``, shape (4, n) [N].

    From the Hertzian law of each wheelset's contact
    (:meth:`~railride.vehicle.contact.HertzContact.load`), half the
    wheelset's: both wheels alike. ``wheels`` and ``rails`` are the wheelset
    and rail (top layer; None: the rigid rail) displacements, shape (4, n)
    [m]; ``irregularity`` (shape (4, n)) is the one under each wheelset,
    computed if not given.
    """
    if irregularity is None:
        irregularity = wheel_irregularity(model, time).T
    rails = np.zeros_like(wheels) if rails is None else rails
    return 0.5 * np.array([contact.load(rails[j] - wheels[j], irregularity[j])
                           for j, contact in enumerate(model.contacts)])
