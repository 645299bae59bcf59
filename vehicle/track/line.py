"""Profiles of a whole line, made window by window: memory flat in its length.

A :class:`~.profile.TrackProfile` holds every sample and one cubic spline
through all of them: 0.5 MB per km at 0.25 m, and more while it is made.
:class:`WindowedProfile` holds only a function that gives the heights of any
range of samples, and builds the cubic spline of a window of samples (with a
margin either side) when a position in it is asked for, keeping the last
few: a segment of a run asks for positions a few kilometres long, so a run
builds each window about once. A cubic spline's dependence on a sample
decays by 2 - sqrt(3) = 0.27 per sample, so with a margin of 512 samples the
window's spline is the spline through the whole profile to round-off
(tested), with the same end conditions.

:func:`graded_line` is a synthesised line whose quality changes along it:
stretches of a stated length, each an independent realisation of the
spectrum (:func:`~.profile.synthesise`, its own seed) scaled by its factor,
passing from one to the next over a blend length with power-complementary
weights (cos and sin of a quarter wave), so that the level's variance moves
smoothly from g_k^2 to g_k+1^2 times the spectrum's. Only the few stretches
around the positions asked for are held.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from collections.abc import Callable

import numpy as np

from ...errors import InputError
from .profile import TrackProfile, check_synthesis, synthesise

__all__ = ["WindowedProfile", "graded_line", "check_grading", "band_sd",
           "WINDOW", "MARGIN"]

#: Samples per spline window, and the margin of samples either side of it.
WINDOW = 8192
MARGIN = 512
_KEEP = 3  # windows (and stretches) kept


class WindowedProfile:
    """Rail heights on a uniform grid from 0, made on demand, cubic-interpolated.

    The interface of :class:`~.profile.TrackProfile` a run uses (``at``,
    ``slope``, ``length``, ``spacing``, ``description``).

    Parameters
    ----------
    samples : int
        Number of samples, at least 4 [-].
    spacing : float
        Sample spacing [m].
    heights : callable
        ``heights(first, stop)``: the heights of samples ``first`` to
        ``stop - 1`` [m].
    description : str
        Where the profile came from.
    level_start : bool
        The profile starts level: the spline is clamped (zero slope) at 0.
    """

    def __init__(self, samples: int, spacing: float,
                 heights: Callable[[int, int], np.ndarray], description: str = "",
                 level_start: bool = False) -> None:
        if int(samples) < 4:
            raise InputError(f"a profile needs at least 4 samples, got {samples}")
        if not (math.isfinite(spacing) and spacing > 0):
            raise InputError(f"spacing={spacing!r} m; allowed: > 0 m")
        self.samples = int(samples)
        self.spacing = float(spacing)
        self.heights = heights
        self.description = description
        self.level_start = level_start
        self._splines: OrderedDict[int, object] = OrderedDict()

    @classmethod
    def from_samples(cls, height, spacing: float, description: str = "",
                     ramp_length: float = 0.0) -> WindowedProfile:
        """A profile of given samples, faded in over ``ramp_length`` [m]."""
        height = np.asarray(height, dtype=float)

        def heights(first, stop):
            return height[first:stop] * _ramp(np.arange(first, stop) * spacing,
                                              ramp_length)

        ramped = f", ramped in over {ramp_length:g} m" if ramp_length > 0 else ""
        return cls(height.size, spacing, heights, description + ramped,
                   level_start=ramp_length > 0)

    @property
    def length(self) -> float:
        """Length of the profile [m]."""
        return (self.samples - 1) * self.spacing

    def at(self, s):
        """Rail height at positions ``s``; zero before the start [m]."""
        return self._evaluate(s, 0)

    def slope(self, s):
        """Rail slope dz/ds at positions ``s``; zero before the start [-]."""
        return self._evaluate(s, 1)

    def _evaluate(self, s, derivative: int):
        s = np.asarray(s, dtype=float)
        if np.size(s) and np.max(s) > self.length + 1e-9:
            raise InputError(
                f"track position {float(np.max(s)):g} m is beyond the end of the "
                f"profile ({self.length:g} m); use a longer profile")
        flat = np.clip(s.ravel(), 0.0, None)
        windows = np.minimum((flat / self.spacing).astype(np.int64) // WINDOW,
                             (self.samples - 1) // WINDOW)
        out = np.empty(flat.size)
        for w in np.unique(windows):
            inside = windows == w
            out[inside] = self._spline(int(w))(flat[inside], derivative)
        return np.where(s.ravel() < 0, 0.0, out).reshape(s.shape)

    def _spline(self, w: int):
        spline = self._splines.get(w)
        if spline is not None:
            self._splines.move_to_end(w)
            return spline
        from scipy.interpolate import CubicSpline

        first = max(w * WINDOW - MARGIN, 0)
        last = min((w + 1) * WINDOW + MARGIN, self.samples - 1)
        start = ((1, 0.0) if self.level_start else (2, 0.0)) if first == 0 \
            else "not-a-knot"
        end = (2, 0.0) if last == self.samples - 1 else "not-a-knot"
        spline = CubicSpline(np.arange(first, last + 1) * self.spacing,
                             self.heights(first, last + 1), bc_type=(start, end))
        self._splines[w] = spline
        if len(self._splines) > _KEEP:
            self._splines.popitem(last=False)
        return spline


def _ramp(s, ramp_length: float):
    """The raised-cosine fade-in of :meth:`TrackProfile.ramped` at ``s`` [-]."""
    if ramp_length <= 0:
        return np.ones_like(s)
    return np.where(s < ramp_length, 0.5 * (1 - np.cos(np.pi * s / ramp_length)),
                    1.0)


def check_grading(stretch_length: float, scales, blend_length: float,
                  longest: float = 0.0) -> np.ndarray:
    """Check a line's grading; returns the factors as an array.

    ``longest`` is the band's longest wavelength [m]: a stretch, one
    realisation of the spectrum, must hold it.

    Raises
    ------
    InputError
        For a stretch shorter than ``longest`` (or not positive), a factor
        that is not positive, or a blend longer than a stretch.
    """
    scales = np.asarray(scales, dtype=float)
    if not (math.isfinite(stretch_length) and stretch_length > 0
            and stretch_length >= longest):
        raise InputError(f"[line] stretch_length={stretch_length!r} m; allowed: > 0 m"
                         + (f" and at least the longest wavelength {longest:g} m"
                            if longest else ""))
    if scales.ndim != 1 or not scales.size or not np.all(np.isfinite(scales)) \
            or np.any(scales <= 0):
        raise InputError(f"[line] stretch_scales={scales.tolist()!r}; allowed: a "
                         "list of factors > 0")
    if not (math.isfinite(blend_length) and 0 <= blend_length <= stretch_length):
        raise InputError(f"[line] blend_length={blend_length!r} m; allowed: 0 to the "
                         f"stretch length {stretch_length:g} m")
    return scales


def graded_line(spectrum, length: float, seed: int, band, spacing: float,
                stretch_length: float, scales, blend_length: float,
                ramp_length: float = 0.0) -> WindowedProfile:
    """A synthesised line in stretches of changing quality (see the module).

    Parameters
    ----------
    spectrum : TrackSpectrum or str
        The irregularity spectrum.
    length : float
        Length of the line [m].
    seed : int
        Seed of the line; stretch k is synthesised with a seed drawn from
        (seed, k).
    band : tuple of float
        Wavelength band (lambda_min, lambda_max) [m].
    spacing : float
        Sample spacing [m].
    stretch_length : float
        Length of a stretch, a whole number of spacings [m].
    scales : sequence of float
        Factor on the level of each stretch, in turn along the line and again
        from the first [-].
    blend_length : float
        Length of the passage from one stretch to the next, centred on their
        boundary, 0 to ``stretch_length`` [m].
    ramp_length : float
        Fade-in at the start [m].

    Raises
    ------
    InputError
        For a bad grading (:func:`check_grading`) or synthesis
        (:func:`~.profile.check_synthesis`).
    """
    scales = check_grading(stretch_length, scales, blend_length, band[1])
    per_stretch = int(round(stretch_length / spacing))
    half_blend = int(math.ceil(blend_length / spacing / 2))
    realisation = (per_stretch + 2 * half_blend) * spacing
    check_synthesis(max(realisation, band[1]), band, spacing, seed)
    samples = int(math.floor(length / spacing + 1e-9)) + 1
    stretches: OrderedDict[int, np.ndarray] = OrderedDict()

    def stretch(k: int) -> np.ndarray:
        """Stretch k's realisation, from sample k * per_stretch - half_blend."""
        if k not in stretches:
            state = np.random.SeedSequence([seed, k]).generate_state(1)[0]
            stretches[k] = synthesise(spectrum, max(realisation, band[1]), int(state),
                                      band, spacing).height
            if len(stretches) > _KEEP:
                stretches.popitem(last=False)
        return stretches[k]

    def heights(first: int, stop: int) -> np.ndarray:
        i = np.arange(first, stop)
        out = np.zeros(i.size)
        main = i // per_stretch
        for k in range(max(int(main.min()) - 1, 0), int(main.max()) + 2):
            w = _stretch_weight(i, k, per_stretch, half_blend)
            used = w > 0
            if not used.any():
                continue
            z = stretch(k)
            out[used] += w[used] * scales[k % scales.size] * \
                z[i[used] - (k * per_stretch - half_blend)]
        return out * _ramp(i * spacing, ramp_length)

    listed = ", ".join(f"{x:g}" for x in scales)
    name = spectrum if isinstance(spectrum, str) else spectrum.name
    return WindowedProfile(
        samples, spacing, heights,
        f"{name}, seed {seed}, band {band[0]:g}-{band[1]:g} m, stretches of "
        f"{stretch_length:g} m x ({listed}) blended over {blend_length:g} m"
        + (f", ramped in over {ramp_length:g} m" if ramp_length > 0 else ""),
        level_start=ramp_length > 0)


def _stretch_weight(i, k: int, per_stretch: int, half_blend: int) -> np.ndarray:
    """Weight of stretch k at samples i: 1 inside, cos/sin across its ends."""
    start, end = k * per_stretch, (k + 1) * per_stretch
    w = ((i >= start) & (i < end)).astype(float)
    if half_blend:
        width = 2 * half_blend
        rising = (i >= start - half_blend) & (i < start + half_blend) & (k > 0)
        w[rising] = np.sin(0.5 * np.pi * (i[rising] - start + half_blend) / width)
        falling = (i >= end - half_blend) & (i < end + half_blend)
        w[falling] = np.cos(0.5 * np.pi * (i[falling] - end + half_blend) / width)
    return w


def band_sd(profile: WindowedProfile, start: float, end: float, band="D1",
            margin: float = 100.0) -> float:
    """Standard deviation of the level band-passed to ``band`` over [start, end) [m].

    The band-pass (:func:`~.quality.band_passed_level`) runs over the range
    and ``margin`` metres either side (within the profile), so that its
    start-up at the ends of the range falls outside it; NaN for a range
    without samples.
    """
    from .quality import band_passed_level

    n = profile.samples
    first = max(int(math.ceil((start - margin) / profile.spacing)), 0)
    stop = min(int(math.floor((end + margin) / profile.spacing)) + 1, n)
    if stop - first < 4:
        return math.nan
    s = np.arange(first, stop) * profile.spacing
    level = band_passed_level(TrackProfile(s - s[0], profile.heights(first, stop)),
                              band)
    inside = (s >= start) & (s < end)
    return float(np.std(level[inside])) if inside.any() else math.nan
