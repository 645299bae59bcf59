"""Frequency weightings of ISO 8041 (used by EN 12299 and ISO 2631).

H(s) = H_h H_l H_t H_s: band limiting high pass (f1, Q1) and low pass
(f2, Q2), acceleration-velocity transition (f3, f4, Q4) and upward step
(f5, Q5, f6, Q6) with gain K, all with Q1 = Q2 = 1/sqrt(2):

    H_h = 1 / (1 + w1/(Q1 s) + w1^2/s^2)
    H_l = 1 / (1 + s/(Q2 w2) + s^2/w2^2)
    H_t = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
    H_s = K (1 + s/(Q5 w5) + s^2/w5^2) / (1 + s/(Q6 w6) + s^2/w6^2) (w5/w6)^2

Weightings are applied as H sampled in the frequency domain, which is the
causal filter's steady-state response (magnitude and phase) at any sampling
rate, turned into one fixed linear filter (:meth:`Weighting.taps`), and never
forward-backward (that would square the magnitude). A bilinear-transformed
digital filter distorts the top of the band at the sampling rates of a run
(250-500 Hz), so none is used.

References
----------
.. [1] ISO 8041:2005, Human response to vibration - Measuring
   instrumentation, Table of weighting parameters (reproduced e.g. in the
   Larson Davis HVM200 Reference Manual, Table 3.1).
.. [2] EN 12299:2009, Railway applications - Ride comfort for passengers
   (Wb vertical, Wd lateral/longitudinal, Wc seat back).
.. [3] ISO 2631-1:1997, Mechanical vibration and shock - Evaluation of human
   exposure to whole-body vibration (Wk, Wd; Table 3 tabulates them).
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError, lookup

__all__ = ["Weighting", "WEIGHTINGS", "HALF_SPAN", "weighting", "iso8041_tolerance"]


@dataclass(frozen=True)
class Weighting:
    """An ISO 8041 frequency weighting (frequencies in Hz).

    Attributes
    ----------
    name : str
        "Wb", "Wc", "Wd" or "Wk".
    f1, f2, f3, f4, q4 : float
        Band limits [Hz], transition frequencies [Hz] and Q [-].
    f5, q5, f6, q6, gain : float or None
        Upward step [Hz], [-] and gain K [-]; None where the weighting has
        no upward step.

    References
    ----------
    .. [1] ISO 8041-1:2017, Human response to vibration - Measuring instrumentation,
       weighting parameters (as reproduced in the Larson Davis HVM200 Reference
       Manual, Table 3.1; the standard's text was not at hand).
    """

    name: str
    f1: float
    f2: float
    f3: float
    f4: float
    q4: float
    f5: float | None = None
    q5: float | None = None
    f6: float | None = None
    q6: float | None = None
    gain: float = 1.0

    def response(self, frequency) -> np.ndarray:
        """Complex frequency response H(i 2 pi f) at frequencies f > 0 [Hz]."""
        f = np.asarray(frequency, dtype=float)
        s = 2j * math.pi * f
        w1, w2, w3, w4 = (2 * math.pi * x for x in (self.f1, self.f2, self.f3, self.f4))
        q = 1 / math.sqrt(2)
        with np.errstate(divide="ignore", invalid="ignore"):
            h = 1.0 / (1.0 + w1 / (q * s) + w1**2 / s**2)
            h = np.where(f == 0, 0.0, h)
        h = h / (1.0 + s / (q * w2) + s**2 / w2**2)
        h = h * (1.0 + s / w3) / (1.0 + s / (self.q4 * w4) + s**2 / w4**2)
        if self.f5 is not None:
            w5, w6 = 2 * math.pi * self.f5, 2 * math.pi * self.f6
            h = h * self.gain * (1.0 + s / (self.q5 * w5) + s**2 / w5**2) / (
                1.0 + s / (self.q6 * w6) + s**2 / w6**2) * (w5 / w6) ** 2
        return h

    def magnitude(self, frequency) -> np.ndarray:
        """|H| at frequencies f [Hz]: the design-goal values [-]."""
        return np.abs(self.response(frequency))

    def taps(self, sample_rate: float) -> np.ndarray:
        """The weighting as a linear filter of 2 L taps, lags -L to L - 1.

        The inverse FFT of H at the bins of a record of 2 L samples, L the
        power of two at or above :data:`HALF_SPAN` x ``sample_rate``: the
        impulse response of the causal filter sampled over +-32 s (its
        slowest part, the 0.4 Hz band limit, decays to 1e-15 within 20 s).
        The taps before lag 0 are the ringing of H cut off at the Nyquist
        frequency. Every weighted signal in railride is this filter's output
        (:meth:`apply`, :class:`~railride.vehicle.ride.streaming.FilterStream`),
        so a record weighted in one piece and in streamed blocks agree to
        round-off.

        Returns
        -------
        numpy.ndarray
            Taps h[j] for lags j - L, j = 0 ... 2 L - 1 [-].
        """
        return _taps(self, float(sample_rate))

    def apply(self, signal, sample_rate: float) -> np.ndarray:
        """Weight a sampled signal: :meth:`taps` convolved with it.

        The filter starts from rest (zero signal before the record) and sees
        zero after it.

        Parameters
        ----------
        signal : array_like
            Uniformly sampled signal (e.g. acceleration [m/s^2]).
        sample_rate : float
            Sampling rate > 0 [Hz].

        Returns
        -------
        numpy.ndarray
            The weighted signal, same length and unit.
        """
        from scipy.signal import fftconvolve

        x = np.asarray(signal, dtype=float)
        if not (math.isfinite(sample_rate) and sample_rate > 0):
            raise InputError(f"sample_rate={sample_rate!r} Hz; allowed: > 0 Hz")
        if x.ndim != 1 or x.size < 2:
            raise InputError("signal must be a 1-D array of at least 2 samples")
        h = self.taps(sample_rate)
        half = h.size // 2
        return fftconvolve(x, h)[half:half + x.size]


#: Half the time span of a weighting's taps [s] (see :meth:`Weighting.taps`).
HALF_SPAN = 32.0


@functools.lru_cache(maxsize=16)
def _taps(weighting: Weighting, sample_rate: float) -> np.ndarray:
    if not (math.isfinite(sample_rate) and sample_rate > 0):
        raise InputError(f"sample_rate={sample_rate!r} Hz; allowed: > 0 Hz")
    half = 1 << int(math.ceil(math.log2(HALF_SPAN * sample_rate)))
    f = np.fft.rfftfreq(2 * half, 1.0 / sample_rate)
    h = np.fft.irfft(weighting.response(f), 2 * half)
    return np.roll(h, half)  # lags -half ... half - 1


#: The weightings of ISO 8041 used here [1]_.
WEIGHTINGS = {
    "Wb": Weighting("Wb", 0.4, 100.0, 16.0, 16.0, 0.55, 2.5, 0.9, 4.0, 0.95, 1.024),
    "Wc": Weighting("Wc", 0.4, 100.0, 8.0, 8.0, 0.63),
    "Wd": Weighting("Wd", 0.4, 100.0, 2.0, 2.0, 0.63),
    "Wk": Weighting("Wk", 0.4, 100.0, 12.5, 12.5, 0.63, 2.37, 0.91, 3.35, 0.91, 1.0),
}


def weighting(name: str) -> Weighting:
    """A weighting by name ("Wb", "Wc", "Wd", "Wk")."""
    return lookup(WEIGHTINGS, name, "frequency weighting")


def iso8041_tolerance(w: Weighting, frequency) -> tuple[np.ndarray, np.ndarray]:
    """Lower and upper tolerance factors on |H| for an instrument.

    +12 %/-11 % (about 1 dB) from one octave above f1 to one octave below f2,
    +26 %/-21 % (about 2 dB) towards the band limits: the tolerance scheme of
    ISO 8041 for frequency weightings. (The primary text was not at hand;
    these are the commonly quoted values, and railride's weightings are
    exact to round-off, far inside either.)

    Returns
    -------
    tuple of numpy.ndarray
        (lower, upper) factors multiplying the design-goal magnitude [-].

    References
    ----------
    .. [1] ISO 8041:2005, tolerance scheme of the frequency weightings (commonly
       quoted values; the standard's text was not at hand).
    """
    f = np.asarray(frequency, dtype=float)
    inner = (f >= 2 * w.f1) & (f <= w.f2 / 2)
    return np.where(inner, 0.89, 0.79), np.where(inner, 1.12, 1.26)
