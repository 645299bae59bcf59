"""The response's wheel loads at every solver step beside the thinned output.

An impact rings faster than an output step may follow: a 5 mrad dipped
joint at 160 km/h, solved at 0.25 ms and written every 5 ms, had given P1
149 kN and P2 146 kN from the output samples against 200 and 97 kN from
every step. The track loading is rated from the step record; these tests
hold its times, its cuts and joins, and that a peak between output samples
is rated at its height.
"""

import math

import numpy as np
import pytest

from railride.errors import InputError
from railride.vehicle.response import VehicleResponse
from railride.vehicle.ride.track_loading import evaluate_track_loading

STEP, EVERY = 2.5e-4, 20  # 0.25 ms written every 5 ms
Q0 = 5e4


def _response(first_step, last_step, load):
    """A response over the output steps first_step..last_step (multiples of
    EVERY), its step record from the step after the previous output time
    (from step 0 at the run's start), Q = load(t) on every wheelset."""
    out = np.arange(first_step, last_step + 1, EVERY)
    steps = np.arange(max(first_step - EVERY + 1, 0), last_step + 1)
    t = out * STEP
    zeros = np.zeros(t.size)
    return VehicleResponse(
        time=t, acceleration_centre=zeros, acceleration_front=zeros,
        acceleration_rear=zeros, bounce=zeros, pitch=zeros, bending=zeros,
        bogie_bounce=np.zeros((2, t.size)), bogie_pitch=np.zeros((2, t.size)),
        element_names=("front_1",), element_compression=np.zeros((1, t.size)),
        element_force=np.zeros((1, t.size)), rail=np.zeros((4, t.size)),
        speed=40.0, time_step=STEP, variant="linear", track_model="lumped",
        primary_deflection=np.zeros((4, t.size)),
        primary_force=np.zeros((4, t.size)),
        wheel_load=np.tile(load(t), (4, 1)), static_wheel_load=(Q0,) * 4,
        wheelset_positions=(11.78, 9.22, -9.22, -11.78),
        wheel_load_steps=np.tile(load(steps * STEP), (4, 1)),
        wheel_load_steps_start=steps[0] * STEP)


def _spike(t):
    """Q0 with a 1 ms half-sine of 100 kN at 0.5126 s, between two outputs."""
    rise = np.clip((t - 0.512) / 1e-3, 0.0, 1.0)
    return Q0 + 1e5 * np.sin(math.pi * rise)


def test_the_step_record_ends_at_the_last_output_time_on_the_step_grid():
    run = _response(0, 4000, _spike)
    time, load = run.step_wheel_load()
    np.testing.assert_array_equal(time, np.arange(4001) * STEP)
    # at the output times the record is the output
    np.testing.assert_array_equal(load[:, ::EVERY], run.wheel_load)


def test_a_peak_between_output_samples_is_rated_at_its_height():
    # the outputs at 0.510 and 0.515 s see Q0 and 0.15 of the spike; rated
    # from the output the peak was lost
    run = _response(0, 4000, _spike)
    assert run.wheel_load.max() < Q0 + 2e4
    loading = evaluate_track_loading(run, defect=(20.0, 1.0))
    # the half-sine's top at 0.5125 s is a step: Q0 + 100 kN to round-off
    assert loading.q_max["wheelset1"] == pytest.approx(Q0 + 1e5, rel=1e-12)
    assert loading.p1["wheelset1"] == pytest.approx(Q0 + 1e5, rel=1e-12)


def test_segments_join_and_a_cut_keeps_the_steps_after_it():
    whole = _response(0, 4000, _spike)
    parts = [_response(0, 1000, _spike), _response(1020, 2500, _spike),
             _response(2520, 4000, _spike)]
    joined = VehicleResponse.concatenate(parts)
    for mine, theirs in zip(joined.step_wheel_load(), whole.step_wheel_load(),
                            strict=True):
        np.testing.assert_array_equal(mine, theirs)
    late = whole.after(0.5)
    time, load = late.step_wheel_load()
    assert time[0] == pytest.approx(0.5) and late.time[0] == pytest.approx(0.5)
    assert load.shape == (4, 4000 - 2000 + 1)
    # the step record is not an output column: the columns stay on one time base
    assert not any("steps" in name for name in whole.columns())
    assert whole.to_pandas().shape[0] == whole.time.size


def test_a_record_cut_without_its_times_is_refused():
    """Cutting every array of a response to its first n samples (an idiom of
    the tests) labelled the record's first steps with the last ones' times
    and rated Q_max 54.5 kN for 194.9 kN; the record now keeps its start and
    is checked against the output times."""
    run = _response(0, 4000, _spike)
    with pytest.raises(InputError, match="wheel_load_steps has 160 steps from t = "
                       "0.0 s, not every step of 0.00025 s up to the last output "
                       "time 0.155 s"):
        VehicleResponse(**{k: (v[..., :160] if k == "wheel_load_steps" else
                               v[..., :32] if isinstance(v, np.ndarray) else v)
                           for k, v in vars(run).items()})


def test_a_rigid_track_run_has_no_wheel_loads_to_give():
    run = _response(0, 400, _spike)
    rigid = VehicleResponse(**{**vars(run), "wheel_load": None,
                               "wheel_load_steps": None, "track_model": "rigid",
                               "wheel_load_steps_start": None})
    with pytest.raises(InputError, match="the rigid track model computes no "
                       "wheel-rail force; allowed: \\[track\\] model = contact"):
        rigid.step_wheel_load()
