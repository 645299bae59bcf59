"""Scenario sections that describe a coach run, and their resolution.

[vehicle] names a coach parameter set and overrides; [element] the mix
element (see :mod:`scenarios.element_study`); [secondary] the suspension
variant(s); [track] the irregularity; [run] speeds, distance and solver step.
"""

from __future__ import annotations

from vehicle.parameters import COACH_UNITS, REFERENCE_COACH, CoachParameters
from vehicle.secondary import VARIANTS, SecondarySuspension
from vehicle.track import (
    TRACK_SPECTRA,
    TrackProfile,
    cosine_dip,
    read_profile_csv,
    synthesise,
)

from .element_study import ELEMENT_SECTION, element_parameters
from .loader import Field

__all__ = [
    "VEHICLE_SECTIONS",
    "coach_parameters",
    "secondary_variants",
    "track_profile",
    "COACH_SETS",
]

#: Named coach parameter sets.
COACH_SETS = {"reference-coach": REFERENCE_COACH}

_VEHICLE = {
    "parameter_set": Field("reference-coach", kind=str, choices=tuple(COACH_SETS),
                           doc="named coach parameter set"),
    **{name: Field(None, unit=unit, doc=f"override of {name} [{unit or '-'}]")
       for name, unit in COACH_UNITS.items() if name != "mix_elements_per_bogie"},
    "mix_elements_per_bogie": Field(None, kind=int, doc="mix elements per bogie"),
}

_SECONDARY = {
    "variants": Field(["nonlinear"], kind=str, many=True, choices=VARIANTS,
                      doc="secondary suspension variant(s)"),
    "stiffness": Field(None, unit="N/m", doc="linear: k per element"),
    "damping": Field(None, unit="N*s/m", doc="linear: c per element"),
    "equivalent_amplitude": Field(0.010, unit="m",
                                  doc="equivalent-linear: matching amplitude"),
    "equivalent_frequency": Field(1.0, unit="Hz",
                                  doc="equivalent-linear: matching frequency"),
}

_TRACK = {
    "spectra": Field(["ore-b176-low"], kind=str, many=True,
                     choices=tuple(TRACK_SPECTRA), doc="irregularity spectra"),
    "seeds": Field([1], kind=int, many=True, doc="seeds of the synthesis"),
    "band_min": Field(3.0, unit="m", doc="shortest wavelength"),
    "band_max": Field(150.0, unit="m", doc="longest wavelength"),
    "spacing": Field(0.25, unit="m", doc="profile sample spacing"),
    "ramp_length": Field(20.0, unit="m", doc="fade-in of the profile"),
    "profile_file": Field("", kind=str,
                          doc="measured profile CSV (distance, height); replaces "
                          "the synthesis"),
    "dip_depth": Field(0.0, unit="m", doc="isolated cosine dip depth (0: none)"),
    "dip_length": Field(10.0, unit="m", doc="isolated cosine dip length"),
    "dip_position": Field(200.0, unit="m", doc="where the dip starts"),
}

_RUN = {
    "speeds": Field([160 / 3.6], unit="m/s", many=True, doc="running speed(s)"),
    "distance": Field(2000.0, unit="m", doc="distance covered by the leading "
                      "wheelset"),
    "time_step": Field(2e-3, unit="s", doc="generalized-alpha step"),
    "output_step": Field(4e-3, unit="s", doc="output interval (multiple of step)"),
    "run_in": Field(5.0, unit="s", doc="time dropped before the metrics"),
}

#: Sections shared by the coach scenario kinds.
VEHICLE_SECTIONS = {
    "vehicle": _VEHICLE,
    "element": ELEMENT_SECTION,
    "secondary": _SECONDARY,
    "track": _TRACK,
    "run": _RUN,
}


def coach_parameters(vehicle: dict, element: dict) -> CoachParameters:
    """Coach parameters from resolved [vehicle] and [element] sections."""
    base = COACH_SETS[vehicle.get("parameter_set", "reference-coach")]
    overrides = {k: v for k, v in vehicle.items()
                 if k != "parameter_set" and v is not None}
    return base.replace(mix_element=element_parameters(element), **overrides)


def secondary_variants(section: dict) -> list[SecondarySuspension]:
    """One :class:`SecondarySuspension` per listed variant."""
    return [
        SecondarySuspension(
            variant, stiffness=section["stiffness"], damping=section["damping"],
            amplitude=section["equivalent_amplitude"],
            frequency=section["equivalent_frequency"],
        )
        for variant in section["variants"]
    ]


def track_profile(track: dict, spectrum: str, seed: int, length: float,
                  base_dir=None) -> TrackProfile:
    """The ramped-in profile a run uses, at least ``length`` long [m].

    A measured ``profile_file`` (relative to the scenario's folder) replaces
    the synthesis; a cosine dip of ``dip_depth`` > 0 is added to either.
    """
    from pathlib import Path

    band = (track["band_min"], track["band_max"])
    if track["profile_file"]:
        path = Path(track["profile_file"])
        if not path.is_absolute() and base_dir is not None:
            path = Path(base_dir) / path
        profile = read_profile_csv(path)
        if profile.length < length:
            raise ValueError(
                f"{path}: the measured profile is {profile.length:.1f} m long; the "
                f"run needs {length:.1f} m"
            )
    else:
        profile = synthesise(spectrum, max(length, band[1]), seed, band,
                             track["spacing"])
    if track["dip_depth"] > 0:
        profile = profile + cosine_dip(track["dip_depth"], track["dip_length"],
                                       track["dip_position"], profile.distance)
    return profile.ramped(min(track["ramp_length"], profile.length))
