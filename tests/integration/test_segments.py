"""Issue 13, check 1: a run solved in segments is the run solved in one.

One generalized-alpha solver carries the run across the segments, the
elements' committed states in the post-step hook; the only difference is the
modified Newton method's Jacobian, recomputed at every segment start, so
the step there converges to the same solution by other iterates. With full
Newton the segmented run equals the single one to round-off (1e-9 of the
signal's peak); with modified Newton within the Newton tolerance (1e-6
relative, :data:`NEWTON_TOLERANCE`), measured 7e-7.
"""

import dataclasses

import numpy as np
import pytest

from railride.vehicle.parameters import REFERENCE_COACH
from railride.vehicle.ride.evaluation import evaluate_ride
from railride.vehicle.track import synthesise

pytestmark = pytest.mark.exudyn
simulation = pytest.importorskip("railride.vehicle.exudyn.simulation")
SPEED = 160 / 3.6
FIELDS = ("acceleration_centre", "acceleration_front", "acceleration_rear",
          "bending", "bogie_bounce", "element_compression", "element_force")


def _run(newton, segment=None, duration=12.0):
    profile = synthesise("ore-b176-low", 600.0, seed=3).ramped(20.0)
    return simulation.simulate(REFERENCE_COACH, "nonlinear", profile, SPEED, duration,
                               time_step=2e-3, output_step=4e-3, newton=newton,
                               segment=segment)


@pytest.fixture(scope="module")
def whole():
    return {newton: _run(newton) for newton in ("full", "modified")}


def _reversal_time(run) -> float:
    """A time where the front element's compression rate changes sign."""
    z = run.element_compression[0]
    rate = np.diff(z)
    index = np.flatnonzero((rate[:-1] > 0) & (rate[1:] < 0) & (run.time[1:-1] > 3.0))
    return float(run.time[index[0] + 1])


def _largest_difference(a, b) -> float:
    return max(np.max(np.abs(getattr(a, f) - getattr(b, f)))
               / np.max(np.abs(getattr(a, f))) for f in FIELDS)


@pytest.mark.parametrize("segment", [1.234, "reversal", 0.002])
def test_full_newton_segments_equal_one_run_to_round_off(whole, segment):
    # 1.234 s = 617 steps: boundaries between output samples (4 ms = 2 steps);
    # "reversal": the first boundary one step after the front element turns
    # from compression to extension (its friction reverses there); 2 ms: a
    # segment per step.
    one = whole["full"]
    if segment == "reversal":
        segment = _reversal_time(one) + 2e-3
    duration = 12.0 if segment != 0.002 else 2.0
    parts = _run("full", segment, duration)
    n = parts.time.size
    # the step times accumulate in another order: equal to 1e-15 s
    np.testing.assert_allclose(parts.time, one.time[:n], rtol=0, atol=1e-12)
    assert _largest_difference(parts, _first(one, n)) < 1e-9


def _first(run, n):
    """The first n output samples of a run."""
    return dataclasses.replace(run, **{
        k: v[..., :n] for k, v in vars(run).items() if isinstance(v, np.ndarray)})


def test_modified_newton_segments_within_the_newton_tolerance(whole):
    one = whole["modified"]
    parts = _run("modified", 1.234)
    assert _largest_difference(parts, one) < 5e-6
    a, b = evaluate_ride(one), evaluate_ride(parts)
    for point in ("centre", "front", "rear"):
        assert b.rms[point] == pytest.approx(a.rms[point], rel=1e-6)
        assert b.n_mvz[point] == pytest.approx(a.n_mvz[point], rel=1e-6)
        assert b.max_filtered[point] == pytest.approx(a.max_filtered[point], rel=1e-6)


def test_segments_yield_consecutive_parts_of_bounded_length():
    profile = synthesise("ore-b176-low", 300.0, seed=3).ramped(20.0)
    parts = list(simulation.simulate_segments(
        REFERENCE_COACH, "linear", profile, SPEED, 5.0, time_step=2e-3,
        output_step=4e-3, segment="1.5 s"))
    assert len(parts) == 4  # 1.5, 1.5, 1.5, 0.5 s
    assert parts[0].time[0] == 0.0
    for before, after in zip(parts, parts[1:], strict=False):
        assert after.time[0] == pytest.approx(before.time[-1] + 4e-3)
    assert max(p.time.size for p in parts) <= 377  # 1.5 s at 4 ms, + t = 0


def test_a_long_run_in_segments_keeps_every_output_time():
    # 400 s at 4 ms (100 000 steps): the solver's time carries the round-off
    # of its sum, and the sensors emptied after each segment must write on
    # the same grid of output times; a missing sample raises (SimulationError)
    # before it could shorten a run
    profile = synthesise("ore-b176-low", 400.0 * SPEED + 100.0, seed=5).ramped(20.0)
    one = simulation.simulate(REFERENCE_COACH, "linear", profile, SPEED, 400.0,
                              time_step=4e-3, output_step=8e-3)
    parts = simulation.simulate(REFERENCE_COACH, "linear", profile, SPEED, 400.0,
                                time_step=4e-3, output_step=8e-3, segment=37.004)
    assert parts.time.size == one.time.size == 50001
    np.testing.assert_allclose(parts.time, np.arange(50001) * 8e-3, rtol=0, atol=1e-8)
    assert _largest_difference(parts, one) < 5e-6
