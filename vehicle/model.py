"""The coach in Exudyn: flexible carbody on two bogies over an irregular track.

Built from its parts, each an Exudyn item:

- carbody: one ``NodeGenericODE2`` with three coordinates, the vertical
  displacements above the front pivot, above the rear pivot and at the
  centre, and an ``ObjectGenericODE2`` with the free-free beam's rigid bounce,
  pitch and first bending mode (:mod:`vehicle.carbody`);
- bogies: a ``NodeGenericODE2`` each (bounce, pitch) with an
  ``ObjectGenericODE2`` holding the bogie inertia, the vehicle side of the
  primary suspension and, as its force user function, the primary force from
  the rail under its two wheelsets (massless wheelsets on rigid contact, each
  delayed by its distance over the speed);
- secondary suspension per bogie: ``CoordinateSpringDamper`` connectors between
  the bogie bounce coordinate and the carbody coordinate above its pivot: the
  hydraulic damper, and either the mix elements through
  :class:`~vehicle.exudyn_connector.CommittedConnectors` (nonlinear; one
  connector carries a bogie's parallel elements) or a linear spring-damper
  per element (linear variants).

Solved with Exudyn's implicit generalized-alpha integrator at a fixed step.
By default the mix elements and the rail input are symbolic user functions
evaluated in C++, recorded from the same kernel code as the Python law; the
element states are committed once per accepted step in the post-step hook.
"""

from __future__ import annotations

import math
from collections.abc import Callable

import exudyn as exu
import numpy as np
from exudyn.advancedUtilities import CreateSymbolicUserFunction
from exudyn.itemInterface import (
    CoordinateSpringDamper,
    MarkerNodeCoordinate,
    NodeGenericODE2,
    ObjectGenericODE2,
    SensorNode,
    SensorObject,
)

from suspension import MixElementLaw

from .carbody import carbody_matrices
from .equations import BOGIES, COORDINATES, bogie_matrices
from .exudyn_connector import CommittedConnectors
from .parameters import CoachParameters
from .response import VehicleResponse
from .secondary import SecondarySuspension
from .track import TrackProfile

__all__ = ["CoachModel", "build_coach", "simulate", "exudyn_modes"]

_OUT = exu.OutputVariableType


class CoachModel:
    """A built Exudyn system of the coach, ready to solve.

    Made by :func:`build_coach` (and solved by :func:`simulate`). Attributes
    hold the Exudyn system (``mbs``), the node numbers and the connectors.
    """

    def __init__(self, params, secondary, profile, speed, time_step, duration,
                 output_step):
        self.params = params
        self.secondary = secondary
        self.profile = profile
        self.speed = speed
        self.time_step = time_step
        self.duration = duration
        self.output_step = output_step
        self.system = exu.SystemContainer()
        self.mbs = self.system.AddSystem()
        self.connectors = CommittedConnectors(
            self.mbs, record_every=max(int(round(output_step / time_step)), 1)
        )
        self.element_objects: list[tuple[str, int]] = []
        self.rail_inputs: list = []  # one _SymbolicRail (symbolic path)
        self.symbolic = False


def _track_positions(params: CoachParameters, speed: float, t) -> np.ndarray:
    """Track position of each wheelset at times ``t``, shape (len(t), 4) [m].

    The leading wheelset starts at the start of the profile; the others
    follow on the flat track before it (zero height).
    """
    x = np.array(params.wheelset_positions)
    return speed * np.atleast_1d(t)[:, None] + (x - x[0])[None, :]


def _rail_inputs(params, profile, speed, time_step, steps):
    """Rail height and velocity under each wheelset at every step, (n+1, 4)."""
    s = _track_positions(params, speed, np.arange(steps + 1) * time_step)
    return profile.at(s), speed * profile.slope(s)


def build_coach(
    params: CoachParameters,
    secondary: SecondarySuspension,
    profile: TrackProfile | None,
    speed: float,
    time_step: float,
    duration: float,
    output_step: float | None = None,
    user_functions: str = "symbolic",
) -> CoachModel:
    """Build the coach as an Exudyn system (not yet solved).

    Parameters
    ----------
    params : CoachParameters
        The coach.
    secondary : SecondarySuspension
        Secondary suspension variant.
    profile : TrackProfile or None
        Rail profile under the wheelsets; None for a flat track (modes).
    speed : float
        Running speed > 0 [m/s].
    time_step : float
        Fixed integration step > 0 [s].
    duration : float
        Simulated time > 0 [s]; the leading wheelset covers speed x duration.
    output_step : float, optional
        Interval of the recorded outputs, a multiple of ``time_step`` [s];
        default ``time_step``.
    user_functions : str
        "symbolic" (default): the mix elements and the rail input are Exudyn
        symbolic user functions, evaluated in C++ from the same kernel code;
        "python": plain Python user functions (the reference path).

    Raises
    ------
    ValueError
        For a non-positive speed, step or duration, an output step that is
        not a multiple of the step, or a profile shorter than the run.
    """
    if user_functions not in ("symbolic", "python"):
        raise ValueError(f"user_functions={user_functions!r} is invalid; allowed: "
                         "symbolic, python")
    for name, value, unit in (("speed", speed, "m/s"), ("time_step", time_step, "s"),
                              ("duration", duration, "s")):
        if not (isinstance(value, int | float) and math.isfinite(value) and value > 0):
            shown = f"{value:g}" if isinstance(value, int | float) else repr(value)
            raise ValueError(f"{name}={shown} {unit} is invalid; allowed: "
                             f"{name} > 0 {unit}")
    output_step = time_step if output_step is None else output_step
    ratio = output_step / time_step
    if not (ratio >= 1 - 1e-9 and abs(ratio - round(ratio)) < 1e-6):
        raise ValueError(
            f"output_step={output_step:g} s must be a whole multiple of "
            f"time_step={time_step:g} s"
        )
    steps = int(round(duration / time_step))
    if profile is not None and speed * steps * time_step > profile.length + 1e-9:
        raise ValueError(
            f"the run covers {speed * duration:.1f} m at {speed:g} m/s for "
            f"{duration:g} s but the profile is {profile.length:.1f} m long"
        )
    model = CoachModel(params, secondary, profile, speed, time_step,
                       steps * time_step, output_step)
    symbolic = user_functions == "symbolic"
    model.symbolic = symbolic
    mbs = model.mbs
    # Each part's own matrices; Exudyn assembles them with the connectors.
    carbody = carbody_matrices(params)
    m_b, k_b, c_b, bk_b, bc_b = bogie_matrices(params)
    node_c = mbs.AddNode(NodeGenericODE2(
        referenceCoordinates=[0.0] * 3, initialCoordinates=[0.0] * 3,
        initialCoordinates_t=[0.0] * 3, numberOfODE2Coordinates=3))
    mbs.AddObject(ObjectGenericODE2(
        nodeNumbers=[node_c], massMatrix=carbody.mass,
        stiffnessMatrix=carbody.stiffness, dampingMatrix=carbody.damping))

    if profile is not None:
        rail, rail_rate = _rail_inputs(params, profile, speed, time_step, steps)
    bogie_nodes = []
    rail_tables = []
    for bogie, (_, _, pivot) in enumerate(BOGIES):
        axles = [2 * bogie, 2 * bogie + 1]
        node_b = mbs.AddNode(NodeGenericODE2(
            referenceCoordinates=[0.0] * 2, initialCoordinates=[0.0] * 2,
            initialCoordinates_t=[0.0] * 2, numberOfODE2Coordinates=2))
        bogie_nodes.append(node_b)
        kwargs = {}
        table = None
        if profile is not None:
            table = rail[:, axles] @ bk_b.T + rail_rate[:, axles] @ bc_b.T
            if not symbolic:
                kwargs = _rail_force_functions(
                    bk_b, bc_b, table, time_step,
                    lambda t, cols=axles: _rail_at(params, profile, speed, t, cols),
                )
        obj_b = mbs.AddObject(ObjectGenericODE2(
            nodeNumbers=[node_b], massMatrix=m_b, stiffnessMatrix=k_b,
            dampingMatrix=c_b, **kwargs))
        if table is not None and symbolic:
            rail_tables.append((obj_b, table))
        m_carbody = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node_c,
                                                       coordinate=pivot))
        m_bogie = mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=node_b, coordinate=0))
        # Compression z_bogie - w_carbody: marker 0 carbody, marker 1 bogie.
        pair = [m_carbody, m_bogie]
        mbs.AddObject(CoordinateSpringDamper(markerNumbers=pair,
                                             damping=params.secondary_damping))
        side = ("front", "rear")[bogie]
        names = [f"{side}_{k + 1}" for k in range(params.mix_elements_per_bogie)]
        if secondary.is_linear:
            k_el, c_el = secondary.kelvin_voigt(params)
            for name in names:
                obj = mbs.AddObject(CoordinateSpringDamper(
                    markerNumbers=pair, stiffness=k_el, damping=c_el))
                model.element_objects.append((name, obj))
        else:
            # The elements of a bogie sit between the same two coordinates:
            # one connector carries them all, each keeps its own record.
            obj = model.connectors.add(MixElementLaw(params.mix_element), pair,
                                       names, symbolic=symbolic)
            model.element_objects += [(name, obj) for name in names]
    if rail_tables:
        model.rail_inputs.append(_SymbolicRail(mbs, rail_tables, time_step,
                                               f"rail_{id(model)}"))
    model.carbody_node = node_c
    model.bogie_nodes = bogie_nodes
    model.steps = steps
    return model


def _rail_at(params, profile, speed, t, cols):
    s = _track_positions(params, speed, t)[0, cols]
    return profile.at(s), speed * profile.slope(s)


def _rail_force_functions(b_k, b_c, table, time_step, fallback):
    """Force and (zero) Jacobian Python user functions of a bogie's rail input.

    The force depends on time only; it reads the precomputed generalised
    forces ``table`` (one row per step) at the step times and evaluates the
    profile elsewhere. The zero Jacobian spares Exudyn a numerical
    differentiation of a function that does not depend on the coordinates.
    """
    last = table.shape[0] - 1
    zero_jacobian = np.zeros((2, 2))

    def force(mbs, t, item_number, q, q_t):
        n = int(round(t / time_step))
        if n <= last and abs(t - n * time_step) <= 1e-7 * time_step:
            return table[n]
        r, r_t = fallback(t)
        return b_k @ r + b_c @ r_t

    def jacobian(mbs, t, item_number, q, q_t, f_ode2, f_ode2_t):
        return zero_jacobian

    return {"forceUserFunction": force, "jacobianUserFunction": jacobian}


class _SymbolicRail:
    """The bogies' rail input as symbolic user functions reading a named vector.

    One named vector holds the generalised rail forces of every bogie; the
    post-step hook after step n loads those of step n + 1 (Exudyn calls it
    once before the first step), so no Python runs inside the Newton
    iterations. This needs fixed steps: the solver's adaptive step reduction
    is switched off, and a failing step stops the run with an error instead
    of silently using the wrong input.
    """

    def __init__(self, mbs, tables, time_step, tag):
        # rows as Python lists: SetVector takes them without conversion
        self.rows = np.hstack([table for _, table in tables]).tolist()
        self.last = len(self.rows) - 1
        self.time_step = time_step
        self.vector = exu.symbolic.Vector(tag, self.rows[0])
        self.functions = []
        vector = self.vector
        def reader(columns):
            def force(mbs, t, itemNumber, q, q_t):
                return [vector[i] for i in columns]
            return force

        for k, (object_number, table) in enumerate(tables):
            columns = range(k * table.shape[1], (k + 1) * table.shape[1])
            function = CreateSymbolicUserFunction(mbs, reader(columns),
                                                  "forceUserFunction", object_number)
            mbs.SetObjectParameter(object_number, "forceUserFunction", function)
            zero = np.zeros((table.shape[1], table.shape[1]))

            def jacobian(mbs, t, item_number, q, q_t, f_ode2, f_ode2_t, zero=zero):
                return zero

            mbs.SetObjectParameter(object_number, "jacobianUserFunction", jacobian)
            self.functions.append(function)  # kept alive: owns the expression

    def advance(self, t: float) -> None:
        """Load the input of the step after the one ending at ``t`` [s]."""
        n = int(t / self.time_step + 1.5)
        self.vector.SetVector(self.rows[n if n < self.last else self.last])


#: Relative Newton tolerance of the coach runs. Exudyn's default is 1e-8;
#: 1e-6 is 9 % faster at 4 ms and leaves the acceleration rms unchanged to
#: five digits (measured against the convergence test's reference), far below
#: the 0.5 % time-step error.
NEWTON_TOLERANCE = 1e-6


def _settings(model: CoachModel, spectral_radius: float, newton: str):
    settings = exu.SimulationSettings()
    ti = settings.timeIntegration
    ti.numberOfSteps = model.steps
    ti.endTime = model.duration
    ti.verboseMode = 0
    ti.generalizedAlpha.spectralRadius = spectral_radius
    ti.newton.useModifiedNewton = newton == "modified"
    ti.newton.relativeTolerance = NEWTON_TOLERANCE
    settings.solution.file.write = False
    settings.solution.sensors.writePeriod = model.output_step
    settings.linearSolver.solverType = exu.LinearSolverType.EXUdense
    if model.rail_inputs:
        ti.adaptiveStep = False  # the symbolic rail input assumes fixed steps
    return settings


def simulate(
    params: CoachParameters,
    secondary: SecondarySuspension,
    profile: TrackProfile,
    speed: float,
    duration: float,
    time_step: float = 1e-3,
    output_step: float | None = None,
    spectral_radius: float = 0.9,
    newton: str = "modified",
    progress: Callable[[float], None] | None = None,
    user_functions: str = "symbolic",
) -> VehicleResponse:
    """Run the coach over a profile in Exudyn and return its response.

    Parameters
    ----------
    params : CoachParameters
        The coach.
    secondary : SecondarySuspension
        Secondary suspension variant.
    profile : TrackProfile
        Rail profile; the leading wheelset starts at its beginning (ramp it in
        with :meth:`TrackProfile.ramped` for a start without a jump).
    speed : float
        Running speed > 0 [m/s].
    duration : float
        Simulated time [s].
    time_step : float
        Fixed generalized-alpha step [s].
    output_step : float, optional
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

    Returns
    -------
    VehicleResponse
        Time series with units per field.
    """
    if newton not in ("modified", "full"):
        raise ValueError(f"newton={newton!r} is invalid; allowed: modified, full")
    if not 0 <= spectral_radius <= 1:
        raise ValueError(f"spectral_radius={spectral_radius!r}; allowed: 0 to 1")
    model = build_coach(params, secondary, profile, speed, time_step, duration,
                        output_step, user_functions)
    mbs = model.mbs
    sensors = {
        "carbody": mbs.AddSensor(SensorNode(nodeNumber=model.carbody_node,
                                            outputVariableType=_OUT.Coordinates,
                                            storeInternal=True, writeToFile=False)),
        "carbody_tt": mbs.AddSensor(SensorNode(
            nodeNumber=model.carbody_node, outputVariableType=_OUT.Coordinates_tt,
            storeInternal=True, writeToFile=False)),
    }
    for i, node in enumerate(model.bogie_nodes):
        sensors[f"bogie{i}"] = mbs.AddSensor(SensorNode(
            nodeNumber=node, outputVariableType=_OUT.Coordinates,
            storeInternal=True, writeToFile=False))
    if secondary.is_linear:
        for name, obj in model.element_objects:
            for kind, var in (("z", _OUT.Displacement), ("f", _OUT.Force)):
                sensors[f"{name}:{kind}"] = mbs.AddSensor(SensorObject(
                    objectNumber=obj, outputVariableType=var, storeInternal=True,
                    writeToFile=False))
    hooks = [rail.advance for rail in model.rail_inputs]
    if progress is not None:
        every = max(model.steps // 100, 1)
        counter = [0]

        def report(t):
            counter[0] += 1
            if counter[0] % every == 0:
                progress(min(t / model.duration, 1.0))

        hooks.append(report)

    def chain(mbs, t):
        for hook in hooks:
            hook(t)
        return True

    if not secondary.is_linear or hooks:
        model.connectors.install(chain=chain if hooks else None)
    mbs.Assemble()
    # Exudyn warns that user functions allocate memory every step; that is
    # known and measured (benchmarks/), not news for every run.
    previous = exu.config.suppressWarnings
    exu.config.suppressWarnings = True
    exu.SetWriteToConsole(False)
    try:
        ok = mbs.SolveDynamic(_settings(model, spectral_radius, newton),
                              solverType=exu.DynamicSolverType.GeneralizedAlpha)
    finally:
        exu.SetWriteToConsole(True)
        exu.config.suppressWarnings = previous
    if not ok:
        raise RuntimeError(
            f"the Exudyn solver failed (speed {speed:g} m/s, step {time_step:g} s); "
            "try a smaller time_step"
        )
    return _collect(model, sensors)


def _sensor(mbs, number):
    data = np.asarray(mbs.GetSensorStoredData(number))
    return data[:, 0], data[:, 1:]


def _collect(model: CoachModel, sensors) -> VehicleResponse:
    mbs = model.mbs
    time, carbody = _sensor(mbs, sensors["carbody"])
    _, carbody_tt = _sensor(mbs, sensors["carbody_tt"])
    bogies = [_sensor(mbs, sensors[f"bogie{i}"])[1] for i in range(2)]
    modal = model_carbody_modal(model, carbody)
    names = [name for name, _ in model.element_objects]
    if model.secondary.is_linear:
        z = np.array([_sensor(mbs, sensors[f"{n}:z"])[1][:, 0] for n in names])
        f = np.array([_sensor(mbs, sensors[f"{n}:f"])[1][:, 0] for n in names])
    else:
        records = [model.connectors.record(n) for n in names]
        z = np.array([_on_times(r.time, r.z, time) for r in records])
        f = np.array([_on_times(r.time, r.force, time) for r in records])
    rail = model.profile.at(_track_positions(model.params, model.speed, time)).T
    return VehicleResponse(
        time=time,
        acceleration_centre=carbody_tt[:, 2],
        acceleration_front=carbody_tt[:, 0],
        acceleration_rear=carbody_tt[:, 1],
        bounce=modal[:, 0],
        pitch=modal[:, 1],
        bending=modal[:, 2],
        bogie_bounce=np.array([b[:, 0] for b in bogies]),
        bogie_pitch=np.array([b[:, 1] for b in bogies]),
        element_names=tuple(names),
        element_compression=z,
        element_force=f,
        rail=rail,
        speed=model.speed,
        time_step=model.time_step,
        variant=model.secondary.variant,
    )


def model_carbody_modal(model: CoachModel, carbody_points: np.ndarray) -> np.ndarray:
    """Bounce [m], pitch [rad], bending [m] from the carbody point coordinates."""
    t = carbody_matrices(model.params).transform
    return np.linalg.solve(t, carbody_points.T).T


def _on_times(t_record, values, t_out):
    """Pick the committed values at the output times (same step grid)."""
    index = np.searchsorted(t_record, t_out - 1e-9)
    index = np.clip(index, 0, len(t_record) - 1)
    return values[index]


def exudyn_modes(params: CoachParameters, secondary: SecondarySuspension):
    """Damped eigenvalues of the linearised coach from Exudyn's own analysis.

    The nonlinear variant is linearised with its equivalent-linear elements.

    Returns
    -------
    tuple of numpy.ndarray
        (eigenvalues with positive imaginary part [1/s], mode shapes over
        :data:`vehicle.equations.COORDINATES`, one column each).
    """
    from exudyn.solver import ComputeODE2Eigenvalues

    linear = secondary if secondary.is_linear else SecondarySuspension(
        "equivalent-linear", amplitude=secondary.amplitude,
        frequency=secondary.frequency)
    model = build_coach(params, linear, None, 1.0, 1e-3, 1e-3)
    model.mbs.Assemble()
    values, vectors = ComputeODE2Eigenvalues(
        model.mbs, computeComplexEigenvalues=True, useAbsoluteValues=False)
    values = np.asarray(values)
    vectors = np.asarray(vectors)
    n = len(COORDINATES)
    keep = values.imag > 1e-9
    return values[keep], vectors[:n, keep]
