"""Coach scenarios: one ride, a side-by-side comparison, a homologation sweep."""

from __future__ import annotations

from .loader import register_kind
from .vehicle_config import VEHICLE_SECTIONS

__all__ = ["COACH_KINDS"]

#: Scenario kinds that describe coach runs.
COACH_KINDS = ("ride",)

register_kind("ride", dict(VEHICLE_SECTIONS))
