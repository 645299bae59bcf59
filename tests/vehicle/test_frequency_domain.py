"""The frequency-domain fast path against the Exudyn time domain."""

import math

import numpy as np
import pytest

from vehicle.frequency_domain import acceleration_spectrum
from vehicle.parameters import REFERENCE_COACH
from vehicle.secondary import SecondarySuspension
from vehicle.track import synthesise, track_spectrum

P = REFERENCE_COACH
SPEED = 160 / 3.6


def test_spectrum_integrates_to_rms_and_scales_with_track_level():
    low = acceleration_spectrum(P, SecondarySuspension("linear"), "ore-b176-low",
                                SPEED)
    high = acceleration_spectrum(P, SecondarySuspension("linear"), "ore-b176-high",
                                 SPEED)
    # The rail PSD integrates to the track rms over the band.
    rail_rms = math.sqrt(np.trapezoid(low.rail_psd, low.frequency))
    assert rail_rms == pytest.approx(track_spectrum("ore-b176-low").rms(), rel=1e-3)
    # linear system: acceleration rms scales with sqrt(A_high / A_low)
    assert high.rms["centre"] / low.rms["centre"] == pytest.approx(
        math.sqrt(1.080 / 0.4032), rel=1e-9)
    assert low.rms["front"] > low.rms["centre"] > 0


@pytest.mark.exudyn
def test_fd_rms_matches_exudyn_time_domain():
    # Second method: a 4 km Exudyn run of the same linear vehicle over a
    # profile synthesised from the same spectrum. The random-phase profile
    # has exact amplitudes; the finite window leaves a few % scatter in the
    # rms. Tolerance 5 %.
    from vehicle.model import simulate

    secondary = SecondarySuspension("linear")
    fd = acceleration_spectrum(P, secondary, "ore-b176-low", SPEED)
    profile = synthesise("ore-b176-low", 4300.0, seed=2).ramped(20.0)
    run = simulate(P, secondary, profile, SPEED, 4000.0 / SPEED, time_step=2e-3,
                   output_step=4e-3).after(5.0)
    for point in ("centre", "front", "rear"):
        td = getattr(run, f"acceleration_{point}").std()
        assert td == pytest.approx(fd.rms[point], rel=0.05), point


def test_bad_input():
    with pytest.raises(ValueError, match="speed=0 m/s is invalid"):
        acceleration_spectrum(P, SecondarySuspension(), "ore-b176-low", 0)
    with pytest.raises(ValueError, match="unknown track spectrum 'ore'"):
        acceleration_spectrum(P, SecondarySuspension(), "ore", 40.0)
