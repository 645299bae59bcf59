"""Running the coach in Exudyn: sensors, hooks, the solve, the response.

:func:`simulate_segments` builds the coach (:func:`~.coach.build_coach`),
adds the sensors, installs the post-step hook (the element commit, the rail
input of the next step, progress), solves with generalized-alpha at a fixed step,
segment by segment, and reads each segment's response out as a
:class:`~railride.vehicle.response.VehicleResponse`; :func:`simulate` joins
them.
:func:`exudyn_modes` is Exudyn's own eigenvalue analysis of the linearised
coach.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator

import exudyn as exu
import numpy as np
from exudyn.itemInterface import SensorNode, SensorObject

from ... import interrupts
from ...errors import SimulationError
from ...units import Allowed, checked_value
from ..linear.carbody import check_floor_positions, standard_points
from ..linear.equations import (
    Modes,
    bogie_transform,
    classify_modes,
    one_per_motion,
    vehicle_equations,
)
from ..parameters import CoachParameters, as_coach
from ..response import VehicleResponse
from ..secondary import SecondarySuspension, as_secondary
from ..track import TrackProfile
from ..track.structure import RIGID, TrackModel
from .coach import CoachModel, build_coach
from .solver import NEWTON_TOLERANCE, SegmentedSolve, release, solver_settings
from .wheels import wheel_irregularity, wheel_loads, wheel_outputs

__all__ = ["simulate", "simulate_segments", "exudyn_modes"]

_OUT = exu.OutputVariableType


def simulate(
    params: CoachParameters,
    secondary: SecondarySuspension | str,
    profile: TrackProfile,
    speed,
    duration,
    time_step=1e-3,
    output_step=None,
    spectral_radius: float = 0.9,
    newton: str = "modified",
    progress: Callable[[float], None] | None = None,
    user_functions: str = "symbolic",
    track: TrackModel = RIGID,
    wheel_defects=(),
    segment=None,
    floor_positions=(),
) -> VehicleResponse:
    """Run the coach over a profile in Exudyn and return its response.

    Parameters
    ----------
    params : CoachParameters or str
        The coach, or a parameter set's name ("reference-coach").
    secondary : SecondarySuspension or str
        Secondary suspension variant ("nonlinear", "linear",
        "equivalent-linear" or a :class:`SecondarySuspension`).
    profile : TrackProfile
        Rail profile; the leading wheelset starts at its beginning (ramp it in
        with :meth:`TrackProfile.ramped` for a start without a jump).
    speed : float or str
        Running speed > 0 [m/s] ("160 km/h").
    duration : float or str
        Simulated time [s].
    time_step : float or str
        Fixed generalized-alpha step [s].
    output_step : float or str, optional
        Output interval, a multiple of ``time_step`` [s].
    spectral_radius : float
        Generalized-alpha spectral radius at infinity, 0 to 1 [-].
    newton : str
        "modified" (Jacobian reused, Exudyn's default) or "full".
    progress : callable, optional
        Called with the fraction done (0-1) about a hundred times.
    user_functions : str
        "symbolic" (default, C++ evaluation of the same kernels) or
        "python"; both give the same response (tested).
    track : TrackModel
        The track model (default rigid: massless wheelsets on the rail).
    wheel_defects : sequence
        Wheel defects (e.g. a wheel flat) on the flexible tracks.
    segment : float or str, optional
        Solve in segments of this simulated time [s] (see
        :func:`simulate_segments`); default one segment.
    floor_positions : sequence of float
        More floor positions ahead of the carbody centre whose acceleration
        is recorded (``acceleration_floor``), beside the centre, front and
        rear [m].

    Returns
    -------
    VehicleResponse
        Time series with units per field.

    Raises
    ------
    InputError
        For bad inputs (see :func:`~.coach.build_coach`).
    SimulationError
        If the solver fails; the message names the run and what to try.
    """
    return VehicleResponse.concatenate(list(simulate_segments(
        params, secondary, profile, speed, duration, time_step, output_step,
        spectral_radius, newton, progress, user_functions, track, wheel_defects,
        segment, floor_positions)))


def simulate_segments(
    params: CoachParameters,
    secondary: SecondarySuspension | str,
    profile: TrackProfile,
    speed,
    duration,
    time_step=1e-3,
    output_step=None,
    spectral_radius: float = 0.9,
    newton: str = "modified",
    progress: Callable[[float], None] | None = None,
    user_functions: str = "symbolic",
    track: TrackModel = RIGID,
    wheel_defects=(),
    segment=None,
    floor_positions=(),
) -> Iterator[VehicleResponse]:
    """Run the coach segment by segment, yielding each segment's response.

    One solver carries the run across the segments
    (:class:`~.solver.SegmentedSolve`): every segment continues from the
    exact state of the previous one, the element states included, and the
    memory is bounded by the segment (the rail input, the outputs and the
    element records are kept for one segment only). The segments joined
    (:meth:`VehicleResponse.concatenate`) are the run :func:`simulate`
    returns; they agree with a run in one segment within the Newton
    tolerance (to round-off with ``newton="full"``; tested).

    Parameters are those of :func:`simulate`; ``segment`` is the simulated
    time of a segment, > 0 [s] (the last one may be shorter), default the
    whole run. The first segment's response starts at t = 0, every later
    one at the first output time after the previous one's end; a segment
    without an output time (shorter than ``output_step``) yields nothing.

    Yields
    ------
    VehicleResponse
        One per segment, in order.
    """
    model = build_coach(as_coach(params), secondary, profile, speed, time_step,
                        duration, output_step, user_functions, track, wheel_defects)
    readout = _Readout(model, floor_positions)
    timing = model.timing
    per_segment = timing.steps if segment is None else max(int(round(checked_value(
        "segment", segment, Allowed("s"), "run") / timing.time_step)), 1)
    settings = solver_settings(
        timing.steps, timing.duration, spectral_radius, newton,
        sensor_period=0.0, relative_tolerance=NEWTON_TOLERANCE,
        # the per-step input tables assume fixed steps
        adaptive_step=not (model.rail_inputs or model.contacts))
    try:
        outputs = _Outputs(model)
        _install_hooks(model, progress)
        model.mbs.Assemble()
        with SegmentedSolve(model.mbs, settings) as solver:
            for first in range(0, timing.steps, per_segment):
                last = min(first + per_segment, timing.steps)
                for table in model.step_tables:
                    table.load(first, last + 1)
                failed_at = solver.advance(last * timing.time_step)
                if failed_at is not None:
                    error = SimulationError(
                        f"the Exudyn solver failed for the {model.secondary.variant} "
                        f"coach at {timing.speed * 3.6:g} km/h, t = {failed_at:g} s of "
                        f"{timing.duration:g} s (track position "
                        f"{timing.speed * failed_at:.1f} m), time_step "
                        f"{timing.time_step:g} s; try a smaller time_step, and check "
                        "the coach parameters for values far from a real vehicle")
                    error.time = failed_at  # for a caller that knows the chainage
                    raise error
                data = outputs.take(solver)
                if data["carbody"][0].size:  # a segment shorter than output_step
                    yield _collect(model, data, readout)  # may have no output time
    finally:
        release(model.system)


def _add_sensors(model: CoachModel) -> dict[str, int]:
    """Internal sensors of the carbody, bogies, wheelsets, track and linear elements."""
    mbs = model.mbs

    def node_sensor(node, variable):
        return mbs.AddSensor(SensorNode(nodeNumber=node, outputVariableType=variable,
                                        storeInternal=True, writeToFile=False))

    sensors = {"carbody": node_sensor(model.carbody_node, _OUT.Coordinates),
               "carbody_tt": node_sensor(model.carbody_node, _OUT.Coordinates_tt)}
    for i, node in enumerate(model.bogie_nodes):
        sensors[f"bogie{i}"] = node_sensor(node, _OUT.Coordinates)
        sensors[f"bogie{i}_t"] = node_sensor(node, _OUT.Coordinates_t)
    for j, node in enumerate(model.wheelset_nodes):
        sensors[f"wheelset{j}"] = node_sensor(node, _OUT.Coordinates)
        sensors[f"wheelset{j}_t"] = node_sensor(node, _OUT.Coordinates_t)
    for j, node in enumerate(model.track_nodes):
        sensors[f"track{j}"] = node_sensor(node, _OUT.Coordinates)
    if model.secondary.is_linear:
        for name, number in model.element_objects:
            for kind, variable in (("z", _OUT.Displacement), ("f", _OUT.Force)):
                sensors[f"{name}:{kind}"] = mbs.AddSensor(SensorObject(
                    objectNumber=number, outputVariableType=variable,
                    storeInternal=True, writeToFile=False))
    return sensors


class _Outputs:
    """The sensors' values at the output times of the segment just solved.

    Exudyn's sensors keep what they record (in C++). They write at every
    step, and the rows of the steps whose index is a multiple of the output
    interval are kept, at the exact times index x step: a sensor write
    period of its own would compare the solver's summed time with sums of
    the period, and their round-off makes it skip or shift writes in long
    runs (measured: one step late now and then over 400 s). After each
    segment the sensors are emptied
    (:meth:`~.solver.SegmentedSolve.empty_sensors`), so they hold one
    segment; a solve writes them once more at its start, a step already
    seen.

    Where the output step is coarser than the solver's and the wheelsets
    run on contacts, the wheelset and rail coordinates of every step are
    kept too (``"wheelset0@steps"``, ...: the first step's index and the
    values): those after an output time up to the next one, the last at the
    output time, so that the segments' step records join without a gap; a
    segment's steps after its last output time wait for the next one's.
    """

    def __init__(self, model: CoachModel) -> None:
        self.mbs = model.mbs
        self.sensors = _add_sensors(model)
        self.time_step = model.timing.time_step
        self.every = model.timing.record_every
        self.last = -1  # last step index taken
        self.kept = -1  # last output step index
        self.fine = [name for name in self.sensors if name.startswith(
            ("wheelset", "track")) and not name.endswith("_t")] \
            if model.contacts and self.every > 1 else []
        # name -> (first step, values of the steps after the last output time)
        self.waiting = {}

    def take(self, solver: SegmentedSolve) -> dict:
        """Sensor name -> (time, values (n, k)) of the segment; empties them."""
        out, steps, fine = {}, None, {}
        for name, number in self.sensors.items():
            data = np.asarray(self.mbs.GetSensorStoredData(number)).reshape(
                -1, 1 + np.size(self.mbs.GetSensorValues(number)))
            n = np.round(data[:, 0] / self.time_step).astype(np.int64)
            new = n > self.last
            keep = new & (n % self.every == 0)
            steps = n[keep]
            out[name] = (steps * self.time_step, data[keep, 1:])
            if name in self.fine:  # a 1-D node: one value a step
                first = int(n[new][0]) if new.any() else self.last + 1
                if np.any(np.diff(n[new]) != 1):
                    raise SimulationError(  # pragma: no cover - a bug, never silent
                        f"solver steps missing after t = {first * self.time_step:g} s")
                fine[name] = (first, data[new, 1])
            del data, n
        owned_to = int(steps[-1]) if steps.size else -1  # the last output step
        for name, (first, values) in fine.items():
            if name in self.waiting:
                start, before = self.waiting.pop(name)
                if start + before.size != first:
                    raise SimulationError(  # pragma: no cover - a bug, never silent
                        f"solver steps missing after t = {start * self.time_step:g} s")
                first, values = start, np.concatenate([before, values])
            count = max(owned_to - first + 1, 0)
            if count:
                out[f"{name}@steps"] = (first, values[:count])
            self.waiting[name] = (first + count, values[count:].copy())
        if steps.size:
            expected = np.arange(self.kept + self.every if self.kept >= 0 else 0,
                                 steps[-1] + 1, self.every)
            if not np.array_equal(steps, expected):
                raise SimulationError(  # pragma: no cover - a bug, never silent
                    f"output samples missing after t = {self.kept * self.time_step:g}"
                    " s")
            self.kept = int(steps[-1])
        self.last = int(np.round(self.mbs.systemData.GetTime() / self.time_step))
        solver.empty_sensors()
        return out


def _install_hooks(model: CoachModel, progress) -> None:
    """One post-step function: commit, rail input, progress, Ctrl-C."""
    hooks = [rail.advance for rail in model.rail_inputs]
    if progress is not None:
        every = max(model.timing.steps // 100, 1)
        duration = model.timing.duration
        counter = [0]

        def report(t):
            counter[0] += 1
            if counter[0] % every == 0:
                progress(min(t / duration, 1.0))

        hooks.append(report)

    def chain(mbs, t):
        for hook in hooks:
            hook(t)
        return not interrupts.stop_now()  # False stops the solver after this step

    model.connectors.install(chain=chain)


class _Readout:
    """Where the carbody's coordinates are read out: the rated floor points."""

    def __init__(self, model: CoachModel, floor_positions) -> None:
        carbody = model.carbody
        self.floor_positions = check_floor_positions(model.params, floor_positions)
        standard = standard_points(model.params)
        self.standard = carbody.at(list(standard.values()), "rated floor position")
        self.floor = (carbody.at(self.floor_positions, "rated floor position")
                      if self.floor_positions else None)
        self.to_modal = np.linalg.inv(carbody.transform)
        self.mode_names = carbody.carbody.mode_names()
        # "bending" is the first symmetric bending mode, wherever it lies
        # among the carbody's modes (the lowest one where it has none)
        self.bending = (self.mode_names.index("bending")
                        if "bending" in self.mode_names else 0)
        self.bogie = [bogie_transform(a) for a in model.element_offsets]


def _collect(model: CoachModel, data: dict, readout: _Readout) -> VehicleResponse:
    """The response of the segment just solved, from its sensor values."""
    time, carbody = data["carbody"]
    carbody_tt = data["carbody_tt"][1]
    # the bogie nodes hold (w at the elements, pitch): back to (bounce, pitch)
    bogies = [data[f"bogie{i}"][1] @ readout.bogie[i].T for i in range(2)]
    bogie_rates = [data[f"bogie{i}_t"][1] @ readout.bogie[i].T for i in range(2)]
    modal = carbody @ readout.to_modal.T
    centre, front, rear = (carbody_tt @ readout.standard.T).T
    names = [name for name, _ in model.element_objects]
    if model.secondary.is_linear:
        z = np.array([data[f"{n}:z"][1][:, 0] for n in names])
        f = np.array([data[f"{n}:f"][1][:, 0] for n in names])
    else:
        records = [model.connectors.record(n) for n in names]
        z = np.array([_on_times(r.time, r.z, time) for r in records])
        f = np.array([_on_times(r.time, r.force, time) for r in records])
        model.connectors.clear_records()
    wheels = ()
    if model.wheelset_nodes:
        wheels = (np.array([data[f"wheelset{j}"][1][:, 0] for j in range(4)]),
                  np.array([data[f"wheelset{j}_t"][1][:, 0] for j in range(4)]),
                  np.array([data[f"track{j}"][1][:, 0] for j in range(4)])
                  if model.track_nodes else None)
    outputs = wheel_outputs(model, time, bogies, bogie_rates, *wheels)
    if "wheelset0@steps" in data:  # Q at every step: impacts outrun the output
        outputs.update(_step_wheel_loads(model, data))
    floor = None if readout.floor is None else readout.floor @ carbody_tt.T
    return VehicleResponse(
        time=time,
        acceleration_centre=centre,
        acceleration_front=front,
        acceleration_rear=rear,
        bounce=modal[:, 0],
        pitch=modal[:, 1],
        bending=modal[:, 2 + readout.bending],
        carbody_modes=modal[:, 2:].T,
        mode_names=readout.mode_names,
        floor_positions=readout.floor_positions,
        acceleration_floor=floor,
        bogie_bounce=np.array([b[:, 0] for b in bogies]),
        bogie_pitch=np.array([b[:, 1] for b in bogies]),
        element_names=tuple(names),
        element_compression=z,
        element_force=f,
        rail=wheel_irregularity(model, time).T,
        speed=model.speed,
        time_step=model.timing.time_step,
        variant=model.secondary.variant,
        track_model=model.track.model,
        wheelset_positions=tuple(model.params.wheelset_positions),
        **outputs,
    )


#: Steps whose wheel loads are computed at once (bounds the temporaries).
_LOAD_BLOCK = 1 << 16


def _step_wheel_loads(model: CoachModel, data: dict) -> dict:
    """``wheel_load_steps`` and its start from the segment's step records."""
    first, values = data["wheelset0@steps"]
    loads = np.empty((4, values.size))
    for a in range(0, values.size, _LOAD_BLOCK):
        block = slice(a, min(a + _LOAD_BLOCK, values.size))
        time = (first + np.arange(block.start, block.stop)) * model.timing.time_step
        loads[:, block] = wheel_loads(
            model, time, np.array([data[f"wheelset{j}@steps"][1][block]
                                   for j in range(4)]),
            np.array([data[f"track{j}@steps"][1][block] for j in range(4)])
            if model.track_nodes else None)
    return {"wheel_load_steps": loads,
            "wheel_load_steps_start": first * model.timing.time_step}


def _on_times(t_record, values, t_out):
    """Pick the committed values at the output times (same step grid)."""
    index = np.searchsorted(t_record, t_out - 1e-9)
    index = np.clip(index, 0, len(t_record) - 1)
    return values[index]


def exudyn_modes(params: CoachParameters,
                 secondary: SecondarySuspension | str = "nonlinear") -> Modes:
    """Damped modes of the linearised coach from Exudyn's own eigenvalue analysis.

    The nonlinear variant is linearised with its equivalent-linear elements.
    The modes are named as :meth:`VehicleEquations.modes
    <railride.vehicle.linear.equations.VehicleEquations.modes>` names them.
    """
    from exudyn.solver import ComputeODE2Eigenvalues

    secondary = as_secondary(secondary)
    linear = secondary if secondary.is_linear else SecondarySuspension(
        "equivalent-linear", amplitude=secondary.amplitude,
        frequency=secondary.frequency)
    model = build_coach(params, linear, None, 1.0, 1e-3, 1e-3)
    try:
        model.mbs.Assemble()
        values, vectors = ComputeODE2Eigenvalues(
            model.mbs, computeComplexEigenvalues=True, useAbsoluteValues=False)
    finally:
        release(model.system)
    values = np.asarray(values)
    equations = vehicle_equations(params, secondary)
    vectors = np.array(vectors[:len(equations.coordinates)], dtype=complex)
    # the bogie nodes hold (w at the elements, pitch): back to (bounce, pitch)
    for (zb, th, _), a in zip(equations.bogies, (params.element_offset_front,
                                                params.element_offset_rear),
                              strict=True):
        vectors[[zb, th]] = bogie_transform(a) @ vectors[[zb, th]]
    keep = one_per_motion(values)
    return classify_modes(equations, values[keep], vectors[:, keep])
