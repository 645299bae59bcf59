"""Line profiles made window by window (issue 13: memory flat in the length).

Independent values: the cubic spline through every sample
(:class:`TrackProfile`, the profile a short run uses) for the windowed
spline, to round-off; the spectrum's own band integral
(:func:`expected_sd`) for the D1 level of each graded stretch, within the
scatter of 5 km stretches.
"""

import numpy as np
import pytest

from railride.errors import InputError
from railride.vehicle.track import TrackProfile, synthesise
from railride.vehicle.track.line import (
    MARGIN,
    WINDOW,
    WindowedProfile,
    band_sd,
    check_grading,
    graded_line,
)
from railride.vehicle.track.quality import expected_sd, longitudinal_level_sd


@pytest.mark.parametrize("ramp", [0.0, 20.0])
def test_windowed_spline_is_the_whole_spline_to_round_off(ramp):
    base = synthesise("ore-b176-low", 3 * WINDOW * 0.25 + 300.0, seed=2)
    whole = base.ramped(ramp) if ramp else base
    windowed = WindowedProfile.from_samples(base.height, 0.25, "x", ramp)
    boundaries = np.arange(1, 4)[:, None] * WINDOW * 0.25  # either side of each
    s = np.concatenate([np.linspace(-5.0, whole.length, 20001),
                        (boundaries + np.array([-0.1, -1e-9, 0.0, 0.13])).ravel()])
    s = s[s <= whole.length]
    scale = np.abs(whole.height).max()
    np.testing.assert_allclose(windowed.at(s), whole.at(s), rtol=0,
                               atol=1e-12 * scale)
    np.testing.assert_allclose(windowed.slope(s), whole.slope(s), rtol=0,
                               atol=1e-10 * scale)
    assert windowed.length == whole.length
    with pytest.raises(InputError, match="beyond the end of the profile"):
        windowed.at(whole.length + 1.0)
    assert MARGIN < WINDOW


def test_graded_stretches_have_the_spectrum_level_times_their_factor():
    scales = [0.5, 2.0, 1.0]
    line = graded_line("ore-b176-low", 30e3, 7, (3.0, 150.0), 0.25, 5000.0, scales,
                       200.0)
    expected = expected_sd("ore-b176-low", "D1")
    for k in range(6):
        # the middle 4 km of each stretch, away from the blends
        sd = band_sd(line, 5000.0 * k + 500.0, 5000.0 * k + 4500.0, "D1")
        # 4 km of D1 (3-25 m) scatter about 5 % (1 sigma); 20 % is 4 sigma
        assert sd == pytest.approx(scales[k % 3] * expected, rel=0.2), k


def test_the_blend_is_continuous_and_the_line_is_seeded():
    line = graded_line("ore-b176-low", 12e3, 7, (3.0, 150.0), 0.25, 5000.0,
                       [0.5, 2.0], 200.0, ramp_length=20.0)
    s = np.arange(0.0, line.length, 0.05)
    z = line.at(s)
    assert np.max(np.abs(np.diff(z))) < 5e-4  # no jump at 5 and 10 km
    assert z[0] == 0.0
    again = graded_line("ore-b176-low", 12e3, 7, (3.0, 150.0), 0.25, 5000.0,
                        [0.5, 2.0], 200.0, ramp_length=20.0)
    np.testing.assert_array_equal(again.at(s[::97]), z[::97])
    other = graded_line("ore-b176-low", 12e3, 8, (3.0, 150.0), 0.25, 5000.0,
                        [0.5, 2.0], 200.0, ramp_length=20.0)
    assert not np.allclose(other.at(s[::97]), z[::97])


def test_band_sd_matches_the_whole_profile_quality():
    profile = synthesise("ore-b176-low", 4000.0, seed=3)
    windowed = WindowedProfile.from_samples(profile.height, 0.25)
    quality = longitudinal_level_sd(profile, "D1", section=1000.0)
    for start, value in zip(quality.start, quality.sd, strict=True):
        if start == 0:  # the whole-profile filter starts up at 0 as well
            continue
        assert band_sd(windowed, start, start + 1000.0) == pytest.approx(value,
                                                                         rel=1e-3)


@pytest.mark.parametrize(("args", "message"), [
    ((0.0, [1.0], 0.0), "stretch_length=0"),
    ((5000.0, [], 0.0), "stretch_scales="),
    ((5000.0, [1.0, -1.0], 0.0), "stretch_scales="),
    ((5000.0, [1.0], 6000.0), "blend_length=6000"),
])
def test_bad_grading(args, message):
    with pytest.raises(InputError, match=message):
        check_grading(*args)


def test_a_windowed_profile_needs_samples():
    with pytest.raises(InputError, match="at least 4 samples"):
        WindowedProfile(3, 0.25, lambda a, b: np.zeros(b - a))
    assert isinstance(synthesise("ore-b176-low", 200.0, 1), TrackProfile)
