"""Track quality: the standard deviation of the longitudinal level in a band.

EN 13848 rates track geometry by the standard deviation of the longitudinal
level band-passed to wavelength ranges D1 (3-25 m), D2 (25-70 m) and D3
(70-150 m), over consecutive sections (200 m in EN 13848-6). The text of
EN 13848 was not at hand: the band limits come from public summaries of
EN 13848-1 (unverified), and the filter is a zero-phase (forward and
backward) Butterworth band-pass between the band's wavelengths, of an order
the caller chooses (default 4) — not necessarily the standard's filter. The
function :func:`band_response` gives the response it applies, so every
number here can be checked against a spectrum's integral.

References
----------
.. [1] EN 13848-1:2019, Railway applications - Track - Track geometry quality
   - Part 1: Characterisation of track geometry (wavelength ranges D1-D3;
   text not at hand, limits as publicly quoted).
.. [2] EN 13848-6:2014, Part 6: Characterisation of track geometry quality
   (the standard deviation over 200 m; text not at hand).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, lookup
from .profile import TrackProfile

__all__ = ["D_BANDS", "FILTER_ORDER", "max_spacing", "SECTION_LENGTH", "TrackQuality",
           "band_response", "band_passed_level", "longitudinal_level_sd",
           "expected_sd", "graded_sections"]

#: EN 13848-1 wavelength ranges of the longitudinal level [m] (as publicly
#: quoted; the standard's text was not at hand).
D_BANDS = {"D1": (3.0, 25.0), "D2": (25.0, 70.0), "D3": (70.0, 150.0)}
#: Order of the Butterworth band-pass applied forward and backward.
FILTER_ORDER = 4
#: Section length of EN 13848-6's standard deviation [m].
SECTION_LENGTH = 200.0


def _band(band) -> tuple[str, tuple[float, float]]:
    if isinstance(band, str):
        return band, lookup(D_BANDS, band, "EN 13848 wavelength band")
    try:
        low, high = (float(x) for x in band)
    except (TypeError, ValueError):
        raise InputError(f"wavelength band {band!r}; allowed: (shortest, longest) "
                         "[m], or one of " + ", ".join(D_BANDS)) from None
    if not 0 < low < high < math.inf:
        raise InputError(f"wavelength band {band!r}; allowed: 0 < shortest < longest "
                         "[m], or one of " + ", ".join(D_BANDS))
    return f"{low:g}-{high:g} m", (low, high)


def max_spacing(band="D1") -> float:
    """The coarsest sample spacing the band-pass of ``band`` takes [m].

    Four samples per shortest wavelength of the band.
    """
    _, (low, _) = _band(band)
    return low / 4


def _sos(wavelengths, spacing: float, order: int):
    from scipy.signal import butter

    low, high = wavelengths
    if not (isinstance(spacing, int | float) and 0 < spacing < math.inf):
        raise InputError(f"sample spacing {spacing!r} m; allowed: > 0")
    if not (isinstance(order, int) and 1 <= order <= 8):
        raise InputError(f"filter order {order!r}; allowed: an integer 1 to 8")
    if spacing > max_spacing(wavelengths):
        raise InputError(f"the band's shortest wavelength {low:g} m needs a sample "
                         f"spacing of at most {max_spacing(wavelengths):g} m; the "
                         f"profile has {spacing:g} m")
    return butter(order, [1.0 / high, 1.0 / low], btype="bandpass", fs=1.0 / spacing,
                  output="sos")


def band_response(omega, band="D1", spacing: float = 0.25,
                  order: int = FILTER_ORDER):
    """Gain of the zero-phase band-pass at spatial angular frequencies Omega.

    Forward and backward filtering squares the Butterworth gain: the result
    is |H(Omega)|^2 of the one-way filter, the factor a variance sees is its
    square.

    Parameters
    ----------
    omega : array_like
        Omega = 2 pi / wavelength [rad/m].
    band : str or (float, float)
        "D1", "D2", "D3" or wavelengths (shortest, longest) [m].
    spacing : float
        Sample spacing of the profile it filters [m].
    order : int
        Butterworth order.
    """
    from scipy.signal import sosfreqz

    _, wavelengths = _band(band)
    omega = np.atleast_1d(np.asarray(omega, dtype=float))
    _, h = sosfreqz(_sos(wavelengths, spacing, order), worN=omega / (2 * math.pi),
                    fs=1.0 / spacing)
    return np.abs(h) ** 2


def band_passed_level(profile: TrackProfile, band="D1",
                      order: int = FILTER_ORDER) -> np.ndarray:
    """The longitudinal level band-passed to ``band``, at the profile's samples [m].

    References
    ----------
    .. [1] EN 13848-1 (the wavelength ranges; filter not the standard's own,
       see the module's description).
    """
    from scipy.signal import sosfiltfilt

    spacing = float(profile.distance[1] - profile.distance[0])
    _, wavelengths = _band(band)
    return sosfiltfilt(_sos(wavelengths, spacing, order), profile.height)


@dataclass(frozen=True)
class TrackQuality:
    """Standard deviation of the band-passed level per section.

    Attributes
    ----------
    band : str
        "D1", "D2", "D3" or the wavelengths.
    wavelengths : tuple of float
        The band [m].
    section : float
        Section length [m].
    start : numpy.ndarray
        Start of each section along the profile [m].
    sd : numpy.ndarray
        Standard deviation of the band-passed level in each section [m].
    """

    band: str
    wavelengths: tuple
    section: float
    start: np.ndarray
    sd: np.ndarray

    def to_pandas(self):
        """One row per section: start [m], standard deviation [mm]."""
        from ...frames import frame

        return frame({"start [m]": self.start, f"{self.band} sd [mm]": self.sd * 1e3})


def longitudinal_level_sd(profile: TrackProfile, band="D1",
                          section: float = SECTION_LENGTH,
                          order: int = FILTER_ORDER) -> TrackQuality:
    """Standard deviation of the band-passed longitudinal level per section.

    The whole profile is filtered once (zero-phase, so a section's value
    does not depend on where it lies in the record); the standard deviation
    is then taken over consecutive sections of ``section`` metres (a last,
    shorter remainder is left out).

    Parameters
    ----------
    profile : TrackProfile
        Synthesised or measured.
    band : str or (float, float)
        "D1" (3-25 m), "D2" (25-70 m), "D3" (70-150 m), or wavelengths [m].
    section : float
        Section length, at least the band's longest wavelength [m].
    order : int
        Butterworth order of the band-pass.

    Raises
    ------
    InputError
        For a section shorter than the band's longest wavelength, a profile
        shorter than one section, a sample spacing too coarse for the band,
        or an unknown band.

    References
    ----------
    .. [1] EN 13848-1 and EN 13848-6 (bands and the 200 m standard deviation;
       texts not at hand, see the module's description).
    """
    name, wavelengths = _band(band)
    if isinstance(section, bool) or not isinstance(section, int | float) \
            or not math.isfinite(section):
        raise InputError(f"section={section!r} m; allowed: a finite length")
    if not section >= wavelengths[1]:
        raise InputError(f"section {section:g} m is too short for {name} "
                         f"({wavelengths[0]:g}-{wavelengths[1]:g} m); allowed: at "
                         f"least the longest wavelength, {wavelengths[1]:g} m")
    spacing = float(profile.distance[1] - profile.distance[0])
    per_section = int(round(section / spacing))
    count = (profile.height.size - 1) // per_section
    if count < 1:
        raise InputError(f"the profile ({profile.distance[-1]:g} m) is shorter than "
                         f"one section of {section:g} m")
    level = band_passed_level(profile, band, order)
    blocks = level[: count * per_section].reshape(count, per_section)
    return TrackQuality(name, wavelengths, float(section),
                        profile.distance[0] + section * np.arange(count),
                        blocks.std(axis=1))


def expected_sd(spectrum, band="D1", spacing: float = 0.25,
                order: int = FILTER_ORDER, synthesis_band=None) -> float:
    """Standard deviation the band-pass leaves of a spectrum [m].

    sqrt(integral of S(Omega) |H(Omega)|^2 dOmega), over the synthesis band
    (the wavelengths a synthesised profile holds; default all of the
    filter's pass band and its skirts, 1-1000 m).
    """
    from .spectra import track_spectrum

    if isinstance(spectrum, str):
        spectrum = track_spectrum(spectrum)
    shortest, longest = synthesis_band or (1.0, 1000.0)
    omega = np.geomspace(2 * math.pi / longest, 2 * math.pi / shortest, 20001)
    gain = band_response(omega, band, spacing, order)
    integrand = spectrum.psd(omega) * gain**2
    return float(math.sqrt(np.trapezoid(integrand, omega)))


def graded_sections(spectrum, count: int, length: float, sd_min: float,
                    sd_max: float, seed: int = 1, band="D1",
                    spacing: float = 0.25, synthesis_band=(1.0, 150.0),
                    order: int = FILTER_ORDER) -> list[tuple[TrackProfile, float]]:
    """Track sections whose band standard deviation spans good to poor track.

    Each section is a realisation of ``spectrum`` (seeds ``seed``,
    ``seed + 1``, ...) scaled so that its standard deviation in ``band``
    over the whole section is the target: ``count`` targets evenly spaced
    from ``sd_min`` to ``sd_max`` [m].

    Returns
    -------
    list of (TrackProfile, float)
        Each section and its band standard deviation [m].

    Raises
    ------
    InputError
        For fewer than 2 sections, targets not 0 < sd_min <= sd_max, or a
        section shorter than the band's or the synthesis's longest wavelength.
    """
    from .profile import synthesise

    if not (isinstance(count, int) and count >= 2):
        raise InputError(f"count={count!r}; allowed: an integer >= 2")
    if not 0 < sd_min <= sd_max:
        raise InputError(f"sd_min={sd_min:g} m and sd_max={sd_max:g} m; allowed: "
                         "0 < sd_min <= sd_max")
    out = []
    for i, target in enumerate(np.linspace(sd_min, sd_max, count)):
        profile = synthesise(spectrum, length, seed + i, synthesis_band, spacing)
        quality = longitudinal_level_sd(profile, band, length, order)
        factor = float(target) / float(quality.sd[0])
        scaled = TrackProfile(profile.distance, profile.height * factor,
                              f"{profile.description}, scaled to {band} sd "
                              f"{target * 1e3:.3g} mm")
        out.append((scaled, float(target)))
    return out
