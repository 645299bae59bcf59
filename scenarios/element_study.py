"""The element study: Figs. 12-17 and the Section 5 numbers of Dumitriu (2016).

Loops come from the time-domain rig (the law driven cycle by cycle until the
friction cycle is stable); stiffness and damping curves from the closed form,
eqs. (13)-(53), with rig points on top. The table puts every number quoted in
Section 5 beside the closed form and the rigs.
"""

from __future__ import annotations

import csv
import io
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from suspension import (
    PARAMETER_UNITS,
    MixElementParameters,
    harmonic_response,
    parameter_set,
    run_rig,
)

from .loader import Field, Scenario, register_kind
from .runner import Progress, atomic_write_text, write_json
from .units import unit_scale

__all__ = [
    "ELEMENT_SECTION",
    "PaperValue",
    "element_parameters",
    "paper_values",
    "paper_quantity",
    "run_element_study",
]

#: The [element] section shared by every scenario that names a mix element.
ELEMENT_SECTION = {
    "parameter_set": Field("dumitriu2016", kind=str, choices=("dumitriu2016",),
                           doc="named mix element parameter set"),
    **{
        name: Field(None, unit=unit, doc=f"override of {name} [{unit}]")
        for name, unit in PARAMETER_UNITS.items()
    },
}

register_kind(
    "element-study",
    {
        "element": ELEMENT_SECTION,
        "study": {
            "methods": Field(["rig", "exudyn"], kind=str, many=True,
                             choices=("rig", "exudyn"),
                             doc="time-domain methods beside the closed form"),
            "loop_amplitude": Field(0.010, unit="m", doc="amplitude of Figs. 12, 14"),
            "large_amplitude": Field(0.030, unit="m",
                                     doc="second amplitude of Figs. 14, 15"),
            "loop_frequencies": Field([0.1, 1.0, 6.0, 8.0], unit="Hz", many=True,
                                      doc="frequencies of Figs. 12, 14"),
            "sweep_frequencies": Field([1.0, 6.0, 8.0], unit="Hz", many=True,
                                       doc="frequencies of Figs. 16, 17"),
            "sweep_amplitude_min": Field(0.006, unit="m", doc="Figs. 16, 17 from"),
            "sweep_amplitude_max": Field(0.050, unit="m", doc="Figs. 16, 17 to"),
            "sweep_points": Field(6, kind=int, doc="rig points per curve"),
            "viscous_frequency_max": Field(10.0, unit="Hz", doc="Fig. 13 up to"),
            "steps_per_cycle": Field(1000, kind=int, doc="rig time steps per cycle"),
        },
    },
)


def element_parameters(section: dict) -> MixElementParameters:
    """Mix element parameters from a resolved [element] section (or overrides).

    Parameters
    ----------
    section : dict
        ``parameter_set`` (name) and optional overrides by field name, SI;
        ``None`` means not overridden.

    Raises
    ------
    ValueError
        For an unknown set or field, or an override out of its range.
    """
    base = parameter_set(section.get("parameter_set", "dumitriu2016"))
    overrides = {
        k: v for k, v in section.items() if k != "parameter_set" and v is not None
    }
    return base.replace(**overrides) if overrides else base


@dataclass(frozen=True)
class PaperValue:
    """One number quoted in Section 5 of the paper, with where it came from.

    Attributes
    ----------
    id : str
        Short identifier.
    quantity : str
        F_eo, F_fo, S_f, D_f, F_vo, F_o, S, D or D_ratio.
    amplitude : float
        Displacement amplitude [m].
    amplitude2 : float or None
        Second amplitude of a ratio D(amplitude)/D(amplitude2) [m].
    frequency : float
        Excitation frequency [Hz].
    value : float
        Quoted value, in ``unit``.
    unit : str
        Unit of the quoted value ("-" for dimensionless).
    digit : float
        Unit of the last quoted digit, in ``unit``.
    source : str
        The sentence of the paper the value comes from.
    """

    id: str
    quantity: str
    amplitude: float
    amplitude2: float | None
    frequency: float
    value: float
    unit: str
    digit: float
    source: str

    def accepts(self, computed: float) -> bool:
        """True if ``computed`` (in ``unit``) rounds or truncates to the value.

        The paper rounds some numbers and truncates others, so a quoted q
        stands for a true value in [q - digit/2, q + digit).
        """
        return self.value - 0.5 * self.digit <= computed < self.value + self.digit


def paper_values() -> list[PaperValue]:
    """The Section 5 numbers, from ``scenarios/data/dumitriu2016_section5.csv``."""
    text = resources.files("scenarios").joinpath(
        "data/dumitriu2016_section5.csv"
    ).read_text(encoding="utf-8")
    rows = csv.DictReader(
        io.StringIO("\n".join(x for x in text.splitlines() if not x.startswith("#")))
    )
    return [
        PaperValue(
            r["id"], r["quantity"], float(r["amplitude_mm"]) * 1e-3,
            float(r["amplitude2_mm"]) * 1e-3 if r["amplitude2_mm"] else None,
            float(r["frequency_hz"]), float(r["value"]), r["unit"],
            float(r["digit"]), r["source"],
        )
        for r in rows
    ]


_QUANTITY = {
    "F_eo": ("elastic", "force_amplitude"),
    "F_fo": ("friction", "force_amplitude"),
    "S_f": ("friction", "stiffness"),
    "D_f": ("friction", "damping"),
    "F_vo": ("viscous", "force_amplitude"),
    "F_o": ("total", "force_amplitude"),
    "S": ("total", "stiffness"),
    "D": ("total", "damping"),
}


def paper_quantity(value: PaperValue, respond) -> float:
    """Compute a quoted quantity, in its quoted unit, with a response provider.

    Parameters
    ----------
    value : PaperValue
        What to compute.
    respond : callable
        ``respond(amplitude, frequency)`` returning a response with
        ``total`` and ``components`` (closed form or rig).
    """
    if value.quantity == "D_ratio":
        return (respond(value.amplitude, value.frequency).total.damping
                / respond(value.amplitude2, value.frequency).total.damping)
    part, measure = _QUANTITY[value.quantity]
    response = respond(value.amplitude, value.frequency)
    component = response.total if part == "total" else response.components[part]
    scale = 1.0 if value.unit == "-" else unit_scale(value.unit)
    return getattr(component, measure) / scale


def _cached(function):
    cache: dict = {}

    def respond(amplitude, frequency):
        key = (round(amplitude, 12), round(frequency, 12))
        if key not in cache:
            cache[key] = function(amplitude, frequency)
        return cache[key]

    return respond


def run_element_study(scenario: Scenario, out: Path, progress: bool = True) -> dict:
    """Run the element study and write its figures, table and metrics to ``out``.

    Parameters
    ----------
    scenario : Scenario
        A resolved scenario of kind "element-study".
    out : pathlib.Path
        Folder to write into.
    progress : bool
        Show progress on stderr.

    Returns
    -------
    dict
        The metrics written to ``metrics.json``.
    """
    from . import element_figures

    params = element_parameters(scenario.section("element"))
    study = scenario.section("study")
    steps = study["steps_per_cycle"]
    closed = _cached(lambda a, f: harmonic_response(params, a, f))
    methods = {"closed-form": closed}
    if "rig" in study["methods"]:
        methods["rig"] = _cached(lambda a, f: run_rig(params, a, f, steps))
    if "exudyn" in study["methods"]:
        from vehicle.element_rig import run_exudyn_rig

        methods["exudyn"] = _cached(
            lambda a, f: run_exudyn_rig(params, a, f, max(steps // 2, 16))
        )
    rig = methods.get("rig", methods.get("exudyn"))

    values = paper_values()
    amplitudes = np.linspace(study["sweep_amplitude_min"],
                             study["sweep_amplitude_max"], study["sweep_points"])
    work = len(values) * len(methods) + 2 * len(study["loop_frequencies"]) + len(
        study["sweep_frequencies"]) * (len(methods) - 1)
    bar = Progress(work, "element study", progress)

    rows = []
    for value in values:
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
                row[f"{name}_vs_closed_form_percent"] = 100.0 * (
                    computed / row["closed-form"] - 1.0
                )
            bar.step(f"{value.id} {name}")
        rows.append(row)

    loops = {}
    for amplitude in (study["loop_amplitude"], study["large_amplitude"]):
        for f in study["loop_frequencies"]:
            loops[(amplitude, f)] = rig(amplitude, f) if rig else None
            bar.step(f"loop {amplitude * 1e3:g} mm {f:g} Hz")
    sweep = {}
    for f in study["sweep_frequencies"]:
        for name, respond in methods.items():
            if name == "closed-form":
                continue
            sweep[(name, f)] = [respond(a, f) for a in amplitudes]
            bar.step(f"sweep {name} {f:g} Hz")

    figures = element_figures.draw_all(out, params, study, loops, sweep, amplitudes)
    _write_table(out, rows)
    metrics = {
        "parameters": params.as_dict(),
        "section5": rows,
        "all_match_paper": all(row["matches_paper"] for row in rows),
        **{
            f"{m}_max_deviation_percent": max(
                abs(row[f"{m}_vs_closed_form_percent"]) for row in rows
            )
            for m in methods if m != "closed-form"
        },
        "figures": figures,
    }
    write_json(out / "metrics.json", metrics)
    _write_report(out, scenario, params, rows, list(methods), figures)
    return metrics


def _fmt(x: float) -> str:
    return f"{x:.4g}" if abs(x) >= 100 else f"{x:.5f}".rstrip("0").rstrip(".")


def _write_table(out: Path, rows: list[dict]) -> None:
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]))
    writer.writeheader()
    writer.writerows(rows)
    atomic_write_text(out / "section5_comparison.csv", buffer.getvalue())


def _write_report(out, scenario, params, rows, methods, figures) -> None:
    rigs = [m for m in methods if m != "closed-form"]
    lines = [
        f"# {scenario.name}: the mix element against Dumitriu (2016), Section 5",
        "",
        scenario.section("scenario")["description"].strip(),
        "",
        "Parameters: " + ", ".join(
            f"{k} = {v:g} {PARAMETER_UNITS[k]}" for k, v in params.as_dict().items()
        ),
        "",
        "The paper's numbers are closed-form values. A quoted value q is "
        "matched when the closed form lies in [q - d/2, q + d), d the unit of "
        "the last quoted digit (the paper rounds some numbers and truncates "
        "others). The time-domain rigs are compared with the closed form, in %.",
        "",
        "| quantity | z_o [mm] | f [Hz] | unit | paper | closed form | matched | "
        + " | ".join(f"{m} | {m} vs c.f. [%]" for m in rigs) + " |",
        "|---|---|---|---|---|---|---|" + "---|---|" * len(rigs),
    ]
    for row in rows:
        lines.append(
            f"| {row['quantity']} | {row['amplitude_mm']:g} | {row['frequency_hz']:g}"
            f" | {row['unit']} | {row['paper']:g} | {_fmt(row['closed-form'])} | "
            f"{'yes' if row['matches_paper'] else 'NO'} | "
            + " | ".join(
                f"{_fmt(row[m])} | {row[f'{m}_vs_closed_form_percent']:+.3f}"
                for m in rigs
            )
            + " |"
        )
    lines += ["", "Figures:", ""] + [f"- `{name}`" for name in figures]
    atomic_write_text(out / "report.md", "\n".join(lines) + "\n")
