"""Isolated rail defects and wheel flats, as irregularities under the wheels.

- :func:`dipped_joint`: a dipped joint or weld of total dip angle 2 alpha
  over a length L: both rails fall at alpha towards the joint and rise at
  alpha after it (a "V" of depth alpha L / 2), the kink that drives the P1
  and P2 forces of Jenkins et al. (1974);
- :func:`cosine_bump`: a local bump (height > 0) or hollow (height < 0) of
  raised-cosine shape;
- :class:`WheelFlat`: a flat on one wheelset's wheels, a raised-cosine
  depression of length l and depth d around the wheel (d = l^2/(8 R) for a
  fresh flat, the depth of a chord of length l), met once per revolution.

A profile holding a dipped joint is interpolated linearly, which keeps the
kink exact (:class:`~.profile.TrackProfile`, ``kinked``).

References
----------
.. [1] H. H. Jenkins, J. E. Stephenson, G. A. Clayton, G. W. Morland,
   D. Lyon, "The effect of track and vehicle parameters on wheel/rail
   vertical dynamic forces", Railway Engineering Journal 3(1), 1974, 2-16.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...units import parse_quantity
from .profile import TrackProfile, check_defect

__all__ = ["dipped_joint", "cosine_bump", "WheelFlat", "check_defect"]


def dipped_joint(angle: float, length: float, position: float,
                 distance, fillet: float = 0.25) -> TrackProfile:
    """A dipped joint of total dip angle ``angle`` = 2 alpha over ``length``.

    Both rails fall at slope alpha towards the joint at the middle and rise
    at alpha after it: the slope changes by 2 alpha at the joint, abruptly.
    The dip's two ends are rounded by parabolas over ``fillet`` of each
    half, so that the joint's kink is the only abrupt change of slope (the
    kink the P1/P2 formula of Jenkins et al. (1974) is about; a sharp entry
    would add its own, opposite, impact). Depth alpha (L/2) (1 - fillet/2).

    Parameters
    ----------
    angle : float
        Total dip angle 2 alpha, the change of slope at the joint [rad].
    length : float
        Length of the dip, the joint at its middle [m].
    position : float
        Where the dip starts [m].
    distance : array_like
        Uniform sample positions of the profile holding it [m].
    fillet : float
        Share of each half rounded at the dip's end, 0 to 1 [-].

    References
    ----------
    .. [1] H. H. Jenkins et al., Railway Engineering Journal 3(1), 1974
       (the total dip angle 2 alpha of a dipped joint).
    """
    s = np.asarray(distance, dtype=float)
    angle, length, position = check_defect(
        "dipped joint", angle, length, position, s[-1], s[1] - s[0], size_unit="rad",
        keys=("dipped joint angle", "dipped joint length", "dipped joint position"))
    if not 0 <= fillet < 1:
        raise InputError(f"dipped joint fillet={fillet!r} is invalid; allowed: "
                         "0 <= fillet < 1")
    alpha, half = 0.5 * angle, 0.5 * length
    e = fillet * half
    x = np.abs(s - (position + half))  # distance from the joint
    # slope alpha from the joint out to half - e, then a parabola to level
    straight = -alpha * (half - 0.5 * e - x)
    rounded = -alpha * (half - x) ** 2 / (2 * e) if e > 0 else np.zeros_like(x)
    z = np.where(x <= half - e, straight, np.where(x < half, rounded, 0.0))
    return TrackProfile(s, z, f"dipped joint 2 alpha = {angle * 1e3:g} mrad over "
                        f"{length:g} m at {position:g} m", kinked=True)


def cosine_bump(height: float, length: float, position: float,
                distance) -> TrackProfile:
    """A raised-cosine bump (height > 0) or hollow (height < 0).

    z = height/2 (1 - cos(2 pi (s - s0)/length)) over the defect [m].
    """
    s = np.asarray(distance, dtype=float)
    height, length, position = check_defect(
        "bump", height, length, position, s[-1], s[1] - s[0], signed=True,
        keys=("bump height", "bump length", "bump position"))
    u = (s - position) / length
    z = np.where((u >= 0) & (u <= 1), 0.5 * height * (1 - np.cos(2 * np.pi * u)),
                 0.0)
    kind = "bump" if height > 0 else "hollow"
    return TrackProfile(s, z, f"{kind} {abs(height) * 1e3:g} mm over {length:g} m "
                        f"at {position:g} m")


@dataclass(frozen=True)
class WheelFlat:
    """A flat on the wheels of one wheelset, met once per revolution.

    Parameters
    ----------
    length : float
        Length l of the flat along the tread [m].
    wheelset : int
        Which wheelset, 1 (leading) to 4.
    wheel_radius : float
        Rolling radius R [m]; the circumference 2 pi R repeats the flat.
    depth : float
        Depth d of the flat [m]; 0 takes a fresh flat's l^2 / (8 R).
    first_contact : float
        Track position of the wheelset where the flat first meets the rail
        [m].

    Lengths are SI numbers or strings with units ("50 mm").

    Raises
    ------
    InputError
        For a length that is not positive or not shorter than the wheel's
        diameter (a chord), a depth that is negative or not below the
        radius, or a wheelset outside 1-4.
    """

    length: float
    wheelset: int
    wheel_radius: float
    depth: float = 0.0
    first_contact: float = 0.0

    def __post_init__(self) -> None:
        for name in ("length", "wheel_radius", "depth", "first_contact"):
            object.__setattr__(self, name, parse_quantity(
                getattr(self, name), "m", f"wheel flat {name}"))
        diameter = 2 * self.wheel_radius  # a flat is a chord of the wheel
        if not (math.isfinite(self.length) and 0 < self.length < diameter):
            raise InputError(f"wheel flat length={self.length!r} m is invalid; "
                             f"allowed: 0 < length < 2 R = {diameter:.3f} m (a chord "
                             "of the wheel)")
        if not (math.isfinite(self.depth) and 0 <= self.depth < self.wheel_radius):
            raise InputError(f"wheel flat depth={self.depth!r} m is invalid; allowed: "
                             f">= 0 m and below R = {self.wheel_radius:.3f} m "
                             "(0: l^2 / (8 R))")
        # no flat of its length is deeper than the straight chord (100 mm on a
        # 50 mm flat ran: 280 wheel lifts, Q_max 377 kN)
        chord = self.wheel_radius - math.sqrt(self.wheel_radius**2 - self.length**2 / 4)
        if self.depth > chord:
            raise InputError(f"wheel flat depth={self.depth!r} m is deeper than a flat "
                             f"{self.length:g} m long can be: the straight chord of "
                             f"that length is {chord * 1e3:.4g} mm deep on a wheel of "
                             f"R = {self.wheel_radius:.3f} m; allowed: a depth up to "
                             "it (0: l^2 / (8 R), a fresh flat)")
        if self.wheelset not in (1, 2, 3, 4):
            raise InputError(f"wheel flat wheelset={self.wheelset!r} is invalid; "
                             "allowed: 1 (leading) to 4")
        if not (math.isfinite(self.first_contact) and self.first_contact >= 0):
            raise InputError(f"wheel flat first_contact={self.first_contact!r} m is "
                             "invalid; allowed: >= 0 m")

    @property
    def effective_depth(self) -> float:
        """d, given or l^2 / (8 R) [m]."""
        return self.depth or self.length**2 / (8 * self.wheel_radius)

    def at(self, positions) -> np.ndarray:
        """The flat's irregularity under each wheelset, like the positions [m].

        Parameters
        ----------
        positions : numpy.ndarray
            Track positions of the four wheelsets, shape (n, 4) [m].
        """
        positions = np.asarray(positions, dtype=float)
        out = np.zeros_like(positions)
        circumference = 2 * math.pi * self.wheel_radius
        phase = np.mod(positions[:, self.wheelset - 1] - self.first_contact,
                       circumference)
        started = positions[:, self.wheelset - 1] >= self.first_contact
        u = phase / self.length
        inside = started & (u <= 1.0)
        out[inside, self.wheelset - 1] = -0.5 * self.effective_depth * (
            1 - np.cos(2 * np.pi * u[inside]))
        return out
