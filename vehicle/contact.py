"""Vertical wheel-rail contact of a wheelset: Hertz, F = C_H delta^(3/2).

Both wheels of a wheelset carry the same load in the vertical plane, so the
wheelset's contact is the two wheels' in parallel: at a common compression
delta each wheel carries C_wheel delta^(3/2), the wheelset twice that,
C_H = 2 C_wheel. Forces here are per wheelset unless a name says per wheel.

The contact constant of one wheel follows Jenkins et al. (1974) for a new
conical tread on a rail, delta = G P^(2/3), G = 3.86 R^-0.115 x 1e-8
m/N^(2/3) with R the wheel radius [m], so C_wheel = G^(-3/2) (for R = 0.46 m,
1.15e11 N/m^1.5). It can also be given directly.

The force law is written, like the mix element's, as a pure kernel against a
math backend, so the same expression is evaluated in Python (tests, the
committed records) and recorded as an Exudyn symbolic user function.

References
----------
.. [1] H. H. Jenkins, J. E. Stephenson, G. A. Clayton, G. W. Morland,
   D. Lyon, "The effect of track and vehicle parameters on wheel/rail
   vertical dynamic forces", Railway Engineering Journal 3(1), 1974, 2-16.
.. [2] K. L. Johnson, Contact Mechanics, Cambridge University Press, 1985,
   ch. 4 (the 3/2 power law of a Hertzian contact).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..units import Allowed, checked_value

__all__ = ["HertzContact", "jenkins_wheel_constant", "contact_kernel",
           "GRAVITY"]

#: Standard gravity [m/s^2].
GRAVITY = 9.80665


def jenkins_wheel_constant(wheel_radius: float) -> float:
    """Hertz constant of one wheel on a rail, C = G^(-3/2) [N/m^1.5].

    Parameters
    ----------
    wheel_radius : float
        Rolling radius R of the wheel [m].

    References
    ----------
    .. [1] H. H. Jenkins et al., Railway Engineering Journal 3(1), 1974:
       G = 3.86 R^-0.115 x 1e-8 m/N^(2/3), new conical tread.
    """
    radius = checked_value("wheel_radius", wheel_radius, Allowed("m"), "contact")
    g = 3.86e-8 * radius ** -0.115
    return g ** -1.5


def contact_kernel(constants, u, irregularity, m):
    """Dynamic contact force increment of a wheelset, for a trial state.

    Parameters
    ----------
    constants : tuple
        (C_H [N/m^1.5], delta_0 [m], Q0 [N]).
    u : scalar
        Rail coordinate minus wheelset coordinate (both upward, about static
        equilibrium) [m]; the compression grows with it.
    irregularity : scalar
        Rail (and wheel) irregularity under the wheelset, upward [m].
    m : backend
        Math backend with ``where``, ``sqrt``.

    Returns
    -------
    scalar
        Q - Q0 [N]: -Q0 when the wheel has left the rail.
    """
    c_h, delta_0, q_0 = constants
    delta = delta_0 + u + irregularity
    positive = m.where(delta > 0, delta, 0.0)
    return c_h * positive * m.sqrt(positive) - q_0


class _Float:
    @staticmethod
    def where(condition, if_true, if_false):
        return if_true if condition else if_false

    sqrt = staticmethod(math.sqrt)


#: Float backend of :func:`contact_kernel`.
FLOAT = _Float()


#: Largest static compression of a wheel-rail contact [m]: a steel wheel on a
#: rail compresses by tens of micrometres (61 um for the reference coach).
MAX_STATIC_COMPRESSION = 1e-3


@dataclass(frozen=True)
class HertzContact:
    """The Hertzian contact of one wheelset at its static load.

    Attributes
    ----------
    constant : float
        C_H of the wheelset (both wheels) [N/m^1.5].
    static_load : float
        Q0, the wheelset's share of the vehicle's weight [N].
    """

    constant: float
    static_load: float

    def __post_init__(self) -> None:
        for name, unit in (("constant", "N/m^1.5"), ("static_load", "N")):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise InputError(f"contact {name}={value!r} {unit} is invalid; "
                                 "allowed: > 0")
        if self.static_compression > MAX_STATIC_COMPRESSION:
            # 1 N/m^1.5 gave 2283 m of compression, every acceleration 0 and PASS
            least = self.static_load / MAX_STATIC_COMPRESSION ** 1.5
            raise InputError(
                f"contact constant {self.constant:g} N/m^1.5 compresses the wheelset's "
                f"contact by {self.static_compression * 1e3:.3g} mm under its static "
                f"load {self.static_load:.6g} N; a wheel on a rail compresses by tens "
                "of micrometres (61 um for the reference coach, Jenkins et al.); "
                f"allowed: a constant of at least {least:.3g} N/m^1.5 (below "
                f"{MAX_STATIC_COMPRESSION * 1e3:g} mm), or contact_constant = 0 for "
                "Jenkins' constant from the wheel radius")

    @property
    def static_compression(self) -> float:
        """delta_0 = (Q0 / C_H)^(2/3) [m]."""
        return (self.static_load / self.constant) ** (2.0 / 3.0)

    @property
    def linear_stiffness(self) -> float:
        """dQ/d delta at the static load, 1.5 C_H delta_0^(1/2) [N/m]."""
        return 1.5 * self.constant * math.sqrt(self.static_compression)

    @property
    def constants(self) -> tuple[float, float, float]:
        """(C_H, delta_0, Q0) for :func:`contact_kernel`."""
        return (self.constant, self.static_compression, self.static_load)

    def load(self, u, irregularity=0.0):
        """Wheel-rail force Q of the wheelset (both wheels) [N].

        ``u`` and ``irregularity`` [m] are numbers (a float back) or arrays
        of one shape (an array back, every sample at once).
        """
        if np.ndim(u) == 0 and np.ndim(irregularity) == 0:
            return self.static_load + contact_kernel(self.constants, u, irregularity,
                                                     FLOAT)
        return self.static_load + contact_kernel(
            self.constants, np.asarray(u, dtype=float),
            np.asarray(irregularity, dtype=float), np)
