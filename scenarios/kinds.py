"""The scenario kinds railride runs, and the function that runs each.

Importing this module registers every kind's schema with the loader.
"""

from __future__ import annotations

from . import element_study, ride  # noqa: F401  (registers the kinds)

__all__ = ["RUNNERS"]

#: {kind: run(scenario, out_folder, progress) -> metrics dict}
RUNNERS = {
    "element-study": element_study.run_element_study,
    "ride": ride.run_ride,
    "comparison": ride.run_comparison,
}
