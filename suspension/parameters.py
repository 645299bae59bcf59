"""Parameters of the mixed coil-spring + rubber element.

The element is the six-parameter model of Dumitriu (2016), built on Berg's
rubber spring model: a bilinear elastic spring, a Maxwell viscous branch and a
smooth friction branch in parallel.

References
----------
.. [1] M. Dumitriu, "A nonlinear model of mix coil spring - rubber for vertical
   suspension of railway vehicle", Archive of Mechanical Engineering 63(1),
   2016, 5-20. doi:10.1515/meceng-2016-0002
.. [2] M. Berg, "A non-linear rubber spring model for rail vehicle dynamics
   analysis", Vehicle System Dynamics 30, 1998, 197-212.
   doi:10.1080/00423119808969447
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

__all__ = [
    "MixElementParameters",
    "PARAMETER_UNITS",
    "DUMITRIU2016_REFERENCE",
    "PARAMETER_SETS",
    "parameter_set",
]

#: SI unit of every field of :class:`MixElementParameters`.
PARAMETER_UNITS: dict[str, str] = {
    "k_e1": "N/m",
    "k_e2": "N/m",
    "z_2": "m",
    "f_f_max": "N",
    "k_v": "N/m",
    "c_v": "N*s/m",
}


@dataclass(frozen=True)
class MixElementParameters:
    """The six parameters of the mix coil-spring + rubber element, SI units.

    Parameters
    ----------
    k_e1 : float
        Elastic stiffness for compression z > 0, eq. (2) of [1]_ [N/m].
    k_e2 : float
        Elastic stiffness for extension z <= 0, eq. (3) of [1]_ [N/m].
    z_2 : float
        Displacement at which the friction force reaches half of ``f_f_max``
        from the virgin state, eqs. (6)-(7); 0 gives Coulomb friction [m].
    f_f_max : float
        Maximum friction force, eqs. (6)-(7) [N].
    k_v : float
        Stiffness of the Maxwell spring, eq. (4) [N/m].
    c_v : float
        Damping of the Maxwell dashpot, eq. (4) [N*s/m].

    Raises
    ------
    ValueError
        If a value is NaN or infinite, a stiffness is not positive, ``z_2`` or
        ``f_f_max`` is negative, or ``c_v`` is not positive. The message names
        the field and the allowed range.

    References
    ----------
    .. [1] M. Dumitriu, Archive of Mechanical Engineering 63(1), 2016.
       doi:10.1515/meceng-2016-0002
    """

    k_e1: float
    k_e2: float
    z_2: float
    f_f_max: float
    k_v: float
    c_v: float

    def __post_init__(self) -> None:
        allowed = {
            "k_e1": (False, "k_e1 > 0 N/m"),
            "k_e2": (False, "k_e2 > 0 N/m"),
            "z_2": (True, "z_2 >= 0 m"),
            "f_f_max": (True, "f_f_max >= 0 N"),
            "k_v": (False, "k_v > 0 N/m"),
            "c_v": (False, "c_v > 0 N*s/m"),
        }
        for name, (zero_ok, rule) in allowed.items():
            raw = getattr(self, name)
            try:
                value = float(raw)
            except (TypeError, ValueError):
                raise ValueError(
                    f"mix element parameter {name}={raw!r} is not a number; "
                    f"allowed: {rule}"
                ) from None
            if not math.isfinite(value):
                raise ValueError(
                    f"mix element parameter {name}={value} is not finite; "
                    f"allowed: {rule}"
                )
            if value < 0 or (value == 0 and not zero_ok):
                raise ValueError(
                    f"mix element parameter {name}={value:g} "
                    f"{PARAMETER_UNITS[name]} is out of range; allowed: {rule}"
                )
            object.__setattr__(self, name, value)

    @property
    def relaxation_time(self) -> float:
        """Maxwell relaxation time tau = c_v / k_v [s]."""
        return self.c_v / self.k_v

    def replace(self, **changes: float) -> MixElementParameters:
        """Return a copy with some fields changed (validated again).

        Raises
        ------
        ValueError
            If a name is not a field of this dataclass.
        """
        unknown = sorted(set(changes) - set(PARAMETER_UNITS))
        if unknown:
            raise ValueError(
                f"unknown mix element parameter {unknown[0]!r}; allowed: "
                + ", ".join(PARAMETER_UNITS)
            )
        return dataclasses.replace(self, **changes)

    def as_dict(self) -> dict[str, float]:
        """Return the parameters as a plain dict in SI units."""
        return dataclasses.asdict(self)


#: Reference parameter set of [1]_, Section 5: k_e1 = 660 kN/m, k_e2 = 540 kN/m,
#: z_2 = 0.2 mm, F_fmax = 0.3 kN, k_v = 125 kN/m, c_v = 2 kNs/m.
DUMITRIU2016_REFERENCE = MixElementParameters(
    k_e1=660e3,
    k_e2=540e3,
    z_2=0.2e-3,
    f_f_max=300.0,
    k_v=125e3,
    c_v=2e3,
)

#: Named parameter sets, each from one published source.
PARAMETER_SETS: dict[str, MixElementParameters] = {
    "dumitriu2016": DUMITRIU2016_REFERENCE,
}


def parameter_set(name: str) -> MixElementParameters:
    """Return a named parameter set.

    Raises
    ------
    ValueError
        If ``name`` is not a key of :data:`PARAMETER_SETS`.
    """
    try:
        return PARAMETER_SETS[name]
    except KeyError:
        raise ValueError(
            f"unknown mix element parameter set {name!r}; allowed: "
            + ", ".join(PARAMETER_SETS)
        ) from None
