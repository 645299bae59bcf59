"""The ``element-study`` kind: Figs. 12-17 and Section 5 of Dumitriu (2016).

Loops come from the time-domain rig (the law driven cycle by cycle until the
friction cycle is stable); stiffness and damping curves from the closed form,
eqs. (13)-(53), with rig points on top. The table puts every number quoted in
Section 5 beside the closed form and the rigs.

References
----------
.. [1] M. Dumitriu, Archive of Mechanical Engineering 63(1), 2016, Section 5
   and Figs. 12-17. doi:10.1515/meceng-2016-0002
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ...errors import InputError
from ...suspension import (
    MixElementParameters,
    harmonic_response,
    paper_quantity,
    paper_values,
    run_rig,
)
from ...suspension.rig import check_rig_input, check_steps_per_cycle
from ..config.build import element_parameters
from ..config.loader import Scenario
from ..output.files import check_run_name, check_writable, run_folder, write_json
from ..output.progress import Progress

__all__ = ["ElementStudy", "run_element_study", "check_element_study",
           "MAX_SWEEP_POINTS"]

#: Most rig points per curve of Figs. 16-17 ([study] sweep_points): as many
#: as the closed-form curve they are drawn over has samples.
MAX_SWEEP_POINTS = 200


@dataclass(frozen=True)
class ElementStudy:
    """What the element study computed.

    Attributes
    ----------
    parameters : MixElementParameters
        The element.
    study : Mapping
        The resolved [study] section.
    section5 : list of dict
        Every number quoted in Section 5: the paper's value, the closed
        form, each rig and its deviation from the closed form [%].
    loops : dict
        (amplitude [m], frequency [Hz]) to the rig's :class:`RigResult`.
    sweep : dict
        (method, frequency [Hz]) to rig results along ``amplitudes``.
    amplitudes : numpy.ndarray
        Amplitudes of the rig points of Figs. 16-17 [m].
    methods : list of str
        "closed-form" and the time-domain methods run.
    """

    parameters: MixElementParameters
    study: dict
    section5: list
    loops: dict
    sweep: dict
    amplitudes: np.ndarray
    methods: list

    def __repr__(self) -> str:
        """One line: what was computed (the numbers: the attributes)."""
        return (f"ElementStudy({len(self.section5)} Section 5 numbers, "
                f"{', '.join(self.methods)}; {len(self.loops)} loop(s))")

    @property
    def all_match_paper(self) -> bool:
        """Every Section 5 number is reproduced within the paper's rounding."""
        return all(row["matches_paper"] for row in self.section5)

    def max_deviation_percent(self, method: str) -> float:
        """Largest deviation of a rig from the closed form over Section 5 [%]."""
        return max(abs(row[f"{method}_vs_closed_form_percent"])
                   for row in self.section5)

    def to_pandas(self):
        """The Section 5 table as a DataFrame indexed by the value's id."""
        from ...frames import require_pandas

        return require_pandas().DataFrame(self.section5).set_index("id")


def _cached(function):
    cache: dict = {}

    def respond(amplitude, frequency):
        key = (round(amplitude, 12), round(frequency, 12))
        if key not in cache:
            cache[key] = function(amplitude, frequency)
        return cache[key]

    return respond


def _methods(params, study) -> dict:
    steps = study["steps_per_cycle"]
    methods = {"closed-form": _cached(lambda a, f: harmonic_response(params, a, f))}
    if "rig" in study["methods"]:
        methods["rig"] = _cached(lambda a, f: run_rig(params, a, f, steps))
    if "exudyn" in study["methods"]:
        from ...vehicle.exudyn.element_rig import run_exudyn_rig

        methods["exudyn"] = _cached(
            lambda a, f: run_exudyn_rig(params, a, f, max(steps // 2, 16)))
    return methods


def _section5_rows(methods, bar) -> list[dict]:
    rows = []
    for value in paper_values():
        row = {"id": value.id, "quantity": value.quantity,
               "amplitude_mm": value.amplitude * 1e3,
               "frequency_hz": value.frequency, "unit": value.unit,
               "paper": value.value}
        for name, respond in methods.items():
            computed = paper_quantity(value, respond)
            row[name] = computed
            if name == "closed-form":
                # The paper's numbers are closed-form values (eqs. 13-53).
                row["matches_paper"] = value.accepts(computed)
            else:
                closed = row["closed-form"]  # 0 for a branch switched off
                row[f"{name}_vs_closed_form_percent"] = (
                    100.0 * (computed / closed - 1.0) if closed else
                    0.0 if computed == 0 else math.nan)
            bar.step(f"{value.id} {name}")
        rows.append(row)
    return rows


def check_element_study(scenario: Scenario, max_memory: int | None = None) -> None:
    """Every check the element study makes before it computes.

    Parameters
    ----------
    scenario : Scenario
        An ``element-study`` scenario.
    max_memory : int, optional
        Memory the study may be estimated to need [bytes] (the rig results
        it keeps for its figures); None: not checked.

    Raises
    ------
    InputError
        For a bad element parameter, an amplitude below 1 um or
        a frequency that is not positive, an amplitude range that is empty,
        sweep points outside 2 to :data:`MAX_SWEEP_POINTS`, steps per cycle
        the rigs do not take, or an estimate above ``max_memory``.
    """
    element_parameters(scenario.section("element"))
    study = scenario.section("study")
    if not 2 <= study["sweep_points"] <= MAX_SWEEP_POINTS:
        raise InputError(f"[study] sweep_points={study['sweep_points']} is invalid; "
                         f"allowed: an integer >= 2 and <= {MAX_SWEEP_POINTS} "
                         "(the closed-form curve under them has 200 samples)")
    if not 0 < study["sweep_amplitude_min"] < study["sweep_amplitude_max"]:
        raise InputError(
            f"[study] sweep_amplitude_min={study['sweep_amplitude_min']:g} m and "
            f"sweep_amplitude_max={study['sweep_amplitude_max']:g} m are invalid; "
            "allowed: 0 < min < max")
    if not study["viscous_frequency_max"] > 0.05:
        raise InputError(f"[study] viscous_frequency_max="
                         f"{study['viscous_frequency_max']:g} Hz is invalid; allowed:"
                         " > 0.05 Hz (Fig. 13 starts there)")
    steps = [study["steps_per_cycle"]]
    if "exudyn" in study["methods"]:
        steps.append(max(study["steps_per_cycle"] // 2, 16))
    try:  # the steps on their own first: named by their key, not an amplitude's
        check_steps_per_cycle(steps[0])
    except InputError as error:
        raise InputError(f"[study] {error}") from None
    for key in ("loop_amplitude", "large_amplitude", "sweep_amplitude_min"):
        for frequency in (*study["loop_frequencies"], *study["sweep_frequencies"]):
            for n in steps:
                try:
                    check_rig_input(study[key], frequency, n)
                except InputError as error:
                    raise InputError(f"[study] {key}: {error}") from None
    if max_memory is not None:
        from .resources import check_resources, estimate_element_study

        rigs = len(study["methods"])
        kept = rigs * (len(paper_values()) + 2 * len(study["loop_frequencies"])
                       + len(study["sweep_frequencies"]) * study["sweep_points"])
        check_resources(estimate_element_study(kept, 1, study["steps_per_cycle"]),
                        max_memory, what=f"the study's {kept} rig results of "
                        f"{study['steps_per_cycle']} steps per cycle",
                        change="lower [study] steps_per_cycle or sweep_points")


def compute_element_study(scenario: Scenario, progress: bool = False) -> ElementStudy:
    """Compute the element study of a resolved ``element-study`` scenario."""
    check_element_study(scenario)
    params = element_parameters(scenario.section("element"))
    study = scenario.section("study")
    methods = _methods(params, study)
    rig = methods.get("rig", methods.get("exudyn"))
    amplitudes = np.linspace(study["sweep_amplitude_min"],
                             study["sweep_amplitude_max"], study["sweep_points"])
    work = (len(paper_values()) * len(methods) + 2 * len(study["loop_frequencies"])
            + len(study["sweep_frequencies"]) * (len(methods) - 1))
    bar = Progress(work, "element study", progress)
    rows = _section5_rows(methods, bar)
    loops = {}
    for amplitude in (study["loop_amplitude"], study["large_amplitude"]):
        for f in study["loop_frequencies"]:
            loops[(amplitude, f)] = rig(amplitude, f) if rig else None
            bar.step(f"loop {amplitude * 1e3:g} mm {f:g} Hz")
    sweep = {}
    for f in study["sweep_frequencies"]:
        for name, respond in methods.items():
            if name != "closed-form":
                sweep[(name, f)] = [respond(a, f) for a in amplitudes]
                bar.step(f"sweep {name} {f:g} Hz")
    return ElementStudy(params, dict(study), rows, loops, sweep, amplitudes,
                        list(methods))


def run_element_study(scenario: Scenario, results: str | Path | None = None,
                      run_name: str | None = None, progress: bool = False,
                      max_memory: int | None = None) -> ElementStudy:
    """Run the element study; with ``results``, write its run folder.

    The folder holds Figs. 12-17 (PNG), ``section5_comparison.csv``,
    ``metrics.json`` and ``report.md`` beside the run record.
    """
    from .validation import validate

    check_run_name(run_name)
    check_writable(results, scenario, run_name)
    validate(scenario, max_memory, results)
    result = compute_element_study(scenario, progress)
    if results is not None:
        with run_folder(scenario, results, run_name,
                        ["dumitriu2016", "berg1998"]) as out:
            write_element_study(out, scenario, result)
    return result


def write_element_study(out: Path, scenario: Scenario, result: ElementStudy) -> None:
    """Everything an element-study run folder holds besides its record."""
    from ..output.element_figures import draw_all
    from ..output.reports import element_report
    from ..output.tables import write_table

    figures = draw_all(out, result.parameters, result.study, result.loops,
                       result.sweep, result.amplitudes)
    write_table(out / "section5_comparison.csv", result.section5)
    write_json(out / "metrics.json", {
        "parameters": result.parameters.as_dict(),
        "section5": result.section5,
        "all_match_paper": result.all_match_paper,
        **{f"{m}_max_deviation_percent": result.max_deviation_percent(m)
           for m in result.methods if m != "closed-form"},
        "figures": figures,
    })
    element_report(out, scenario, result.parameters, result.section5,
                   result.methods, figures)
