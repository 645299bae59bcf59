"""Ride evaluation of a coach run: comfort, carbody statistics, modal peaks."""

from __future__ import annotations

from dataclasses import asdict, dataclass

import numpy as np

from .comfort import (
    carbody_statistics,
    comfort_scale,
    mean_comfort_vertical,
    response_psd,
    sperling_wz,
)
from .response import VehicleResponse

__all__ = ["RideMetrics", "evaluate_ride", "POINTS", "peak_in"]

#: Carbody points rated: name and the response field holding the acceleration.
POINTS = {"centre": "acceleration_centre", "front": "acceleration_front",
          "rear": "acceleration_rear"}

#: Where to look for the rigid-body (bounce/pitch) and bending peaks [Hz].
BOUNCE_BAND = (0.5, 3.0)
BENDING_BAND = (4.0, 15.0)


@dataclass(frozen=True)
class RideMetrics:
    """Ride metrics of one run, SI units; one value per carbody point.

    Attributes
    ----------
    rms : dict
        Unfiltered acceleration rms [m/s^2].
    n_mvz : dict
        EN 12299 mean comfort, vertical part [-].
    comfort_class : dict
        Its verbal class [-].
    wz : dict
        Sperling ride index Wz [-].
    max_filtered : dict
        EN 14363-style 0.4-10 Hz maximum (0.15/99.85 % percentiles) [m/s^2].
    rms_filtered : dict
        EN 14363-style 0.4-10 Hz rms [m/s^2].
    passes : dict
        Both carbody statistics within the limits [-].
    limits : dict
        Limits used, "rms" and "max" [m/s^2].
    bounce_peak : float
        Frequency of the largest peak of the carbody bounce acceleration PSD
        in 0.5-3 Hz [Hz] (above the undamped bounce frequency: the track
        input rises towards low frequencies, the acceleration with w^2).
    bending_peak : float
        Frequency of the largest peak of the bending acceleration PSD in
        4-15 Hz [Hz].
    bounce_rms, pitch_rms, bending_rms : float
        Rms of the modal coordinates [m], [rad], [m].
    element_compression_max : float
        Largest secondary element compression, any element [m].
    element_force_rms : float
        Rms of the secondary element force, mean over elements [N].
    duration : float
        Evaluated time after the run-in [s].
    """

    rms: dict
    n_mvz: dict
    comfort_class: dict
    wz: dict
    max_filtered: dict
    rms_filtered: dict
    passes: dict
    limits: dict
    bounce_peak: float
    bending_peak: float
    bounce_rms: float
    pitch_rms: float
    bending_rms: float
    element_compression_max: float
    element_force_rms: float
    duration: float

    @property
    def all_pass(self) -> bool:
        """True if every carbody point is within the limits."""
        return all(self.passes.values())

    def flat(self) -> dict:
        """One flat dict ("rms_centre", ...) for tables."""
        out = {}
        for key, value in asdict(self).items():
            if isinstance(value, dict):
                for sub, v in value.items():
                    out[f"{key}_{sub}"] = v
            else:
                out[key] = value
        out["all_pass"] = self.all_pass
        return out


def peak_in(frequency, psd, band) -> float:
    """Frequency of the largest PSD value inside a band [Hz]."""
    f = np.asarray(frequency)
    inside = (f >= band[0]) & (f <= band[1])
    if not np.any(inside):
        return float("nan")
    return float(f[inside][np.argmax(np.asarray(psd)[inside])])


def evaluate_ride(response: VehicleResponse, run_in: float = 5.0,
                  limits: dict | None = None) -> RideMetrics:
    """Rate a run as the standards do, after a run-in.

    Parameters
    ----------
    response : VehicleResponse
        The run.
    run_in : float
        Time dropped at the start (ramp-in and the filters' own start) [s].
    limits : dict, optional
        Carbody limits "rms" and "max" [m/s^2] (default
        :data:`vehicle.comfort.CARBODY_LIMITS`).

    Raises
    ------
    ValueError
        If less than 5 s remain after the run-in, or the output rate is below
        200 Hz (Wb reaches 80 Hz).
    """
    fs = response.sample_rate
    dt = 1.0 / fs
    if fs < 200 - 1e-6:
        raise ValueError(
            f"the output rate {fs:g} Hz is too low for ride metrics; allowed: "
            ">= 200 Hz (output_step <= 5 ms)"
        )
    duration = response.time[-1] - response.time[0] - run_in
    if duration < 5.0:
        raise ValueError(
            f"only {max(duration, 0):g} s remain after the {run_in:g} s run-in; "
            "ride metrics need at least 5 s"
        )
    start = int(round(run_in * fs))
    out = {k: {} for k in ("rms", "n_mvz", "comfort_class", "wz", "max_filtered",
                           "rms_filtered", "passes")}
    stats_limits = None
    for point, field in POINTS.items():
        a = getattr(response, field)
        comfort = mean_comfort_vertical(a, fs, discard=run_in)
        stats = carbody_statistics(a, fs, limits, discard=run_in)
        stats_limits = stats.limits
        out["rms"][point] = float(a[start:].std())
        out["n_mvz"][point] = comfort.n_mvz
        out["comfort_class"][point] = comfort_scale(comfort.n_mvz)
        out["wz"][point] = sperling_wz(a[start:], fs)
        out["max_filtered"][point] = stats.maximum
        out["rms_filtered"][point] = stats.rms
        out["passes"][point] = stats.passes
    # Peaks of the modal accelerations, as they show in the carbody PSDs.
    def acceleration(x):
        return np.gradient(np.gradient(x[start:], dt), dt)

    f, g_bounce = response_psd(acceleration(response.bounce), fs)
    _, g_bending = response_psd(acceleration(response.bending), fs)
    z = response.element_compression[:, start:]
    force = response.element_force[:, start:]
    return RideMetrics(
        **out, limits=stats_limits,
        bounce_peak=peak_in(f, g_bounce, BOUNCE_BAND),
        bending_peak=peak_in(f, g_bending, BENDING_BAND),
        bounce_rms=float(response.bounce[start:].std()),
        pitch_rms=float(response.pitch[start:].std()),
        bending_rms=float(response.bending[start:].std()),
        element_compression_max=float(np.max(np.abs(z))),
        element_force_rms=float(np.mean(force.std(axis=1))),
        duration=float(duration),
    )
