"""A synthesised line whose track quality changes along it.

One realisation of a spectrum (:func:`~.profile.synthesise`) over the whole
line, multiplied by an envelope g(s) that is constant over each stretch and
passes from one stretch's factor to the next over a blend length with a
raised cosine. Where g is constant the level is the spectrum's scaled by g,
so its standard deviation in any band (D1, ...) is g times the spectrum's
(:func:`~.quality.expected_sd`); the blends are short beside the stretches.
"""

from __future__ import annotations

import math

import numpy as np

from ...errors import InputError
from .profile import TrackProfile

__all__ = ["quality_envelope", "graded_line"]


def quality_envelope(distance, stretch_length: float, scales,
                     blend_length: float) -> np.ndarray:
    """The factor g(s) on the level at each distance [-].

    Parameters
    ----------
    distance : array_like
        Positions along the line from 0 [m].
    stretch_length : float
        Length of a stretch of one factor, > 0 [m].
    scales : sequence of float
        Factors of the stretches (> 0), used in turn along the line and
        again from the first when the line is longer [-].
    blend_length : float
        Length over which one factor passes to the next, centred on the
        stretch boundary, 0 to ``stretch_length`` [m].

    Raises
    ------
    InputError
        For a non-positive length or factor, or a blend longer than a stretch.
    """
    scales = np.asarray(scales, dtype=float)
    if not (math.isfinite(stretch_length) and stretch_length > 0):
        raise InputError(f"stretch_length={stretch_length!r} m; allowed: > 0 m")
    if scales.ndim != 1 or not scales.size or not np.all(np.isfinite(scales)) \
            or np.any(scales <= 0):
        raise InputError(f"stretch_scales={scales.tolist()!r}; allowed: a list of "
                         "factors > 0")
    if not (math.isfinite(blend_length) and 0 <= blend_length <= stretch_length):
        raise InputError(f"blend_length={blend_length!r} m; allowed: 0 to the "
                         f"stretch length {stretch_length:g} m")
    s = np.asarray(distance, dtype=float)
    index = np.floor(s / stretch_length).astype(int)
    g = scales[index % scales.size]
    if blend_length > 0:
        # distance past the nearest boundary at or after the first stretch
        boundary = np.round(s / stretch_length) * stretch_length
        near = (np.abs(s - boundary) < blend_length / 2) & (boundary > 0)
        k = np.round(s[near] / stretch_length).astype(int)
        before, after = scales[(k - 1) % scales.size], scales[k % scales.size]
        w = 0.5 * (1 + np.sin(np.pi * (s[near] - boundary[near]) / blend_length))
        g = g.copy()
        g[near] = before + (after - before) * w
    return g


def graded_line(profile: TrackProfile, stretch_length: float, scales,
                blend_length: float) -> TrackProfile:
    """The profile with its level multiplied by :func:`quality_envelope`."""
    g = quality_envelope(profile.distance, stretch_length, scales, blend_length)
    listed = ", ".join(f"{x:g}" for x in np.asarray(scales, dtype=float))
    return TrackProfile(profile.distance, profile.height * g,
                        f"{profile.description}, graded in {stretch_length:g} m "
                        f"stretches x ({listed})", level_start=profile.level_start,
                        kinked=profile.kinked)
