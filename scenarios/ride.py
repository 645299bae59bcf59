"""Coach scenarios: one ride, a side-by-side comparison, a homologation sweep.

All three share the sections of :mod:`scenarios.vehicle_config` and
[limits]; every list ([track] spectra and seeds, [run] speeds, [secondary]
variants) spans the grid of runs:

- ``ride``: one run (every list of length one), with its time series,
  figures and report;
- ``comparison``: the variants side by side on the same track at each
  speed, one table and overlaid figures;
- ``sweep``: the whole grid through :mod:`scenarios.sweep` (parallel,
  resumable), one table of metrics, figures against speed, pass/fail.
"""

from __future__ import annotations

import csv
import io
import math
import time
from dataclasses import dataclass
from pathlib import Path

from vehicle.comfort import CARBODY_LIMITS

from .loader import Field, Scenario, register_kind
from .runner import Progress, atomic_write_text, write_json
from .vehicle_config import (
    VEHICLE_SECTIONS,
    coach_parameters,
    secondary_variants,
    track_profile,
)

__all__ = ["RunPoint", "grid", "check_point", "run_point", "run_ride",
           "run_comparison",
           "metrics_row", "COACH_KINDS"]

COACH_KINDS = ("ride", "comparison", "sweep")

_LIMITS = {
    "rms": Field(CARBODY_LIMITS["rms"], unit="m/s^2",
                 doc="limit of the 0.4-10 Hz rms (UIC 518 / EN 14363 lead)"),
    "max": Field(CARBODY_LIMITS["max"], unit="m/s^2",
                 doc="limit of the 0.4-10 Hz 0.15/99.85 % maximum"),
}
_SWEEP = {
    "workers": Field(1, kind=int, doc="local worker processes (--workers wins)"),
}
for _kind in COACH_KINDS:
    sections = {**VEHICLE_SECTIONS, "limits": _LIMITS}
    if _kind == "sweep":
        sections["sweep"] = _SWEEP
    register_kind(_kind, sections)


@dataclass(frozen=True)
class RunPoint:
    """One grid point of a coach scenario.

    Attributes
    ----------
    spectrum : str
        Track spectrum name.
    seed : int
        Track synthesis seed.
    speed : float
        Running speed [m/s].
    variant : str
        Secondary suspension variant.
    """

    spectrum: str
    seed: int
    speed: float
    variant: str

    @property
    def key(self) -> str:
        """A file-name-safe identifier of the point."""
        return (f"{self.spectrum}_seed{self.seed}_{self.speed * 3.6:.1f}kmh_"
                f"{self.variant}")

    def as_task(self) -> dict:
        """The fields, for ``RunPoint(**fields)`` in another process."""
        return {"spectrum": self.spectrum, "seed": self.seed, "speed": self.speed,
                "variant": self.variant}

    def as_dict(self) -> dict:
        """Plain values, speed in m/s and km/h."""
        return {"spectrum": self.spectrum, "seed": self.seed, "speed": self.speed,
                "speed_kmh": self.speed * 3.6, "variant": self.variant}


def grid(scenario: Scenario) -> list[RunPoint]:
    """Every grid point: spectra x seeds x speeds x variants."""
    track, run = scenario.section("track"), scenario.section("run")
    variants = scenario.section("secondary")["variants"]
    points = [RunPoint(spectrum, seed, speed, variant)
              for spectrum in track["spectra"] for seed in track["seeds"]
              for speed in run["speeds"] for variant in variants]
    if len({p.key for p in points}) != len(points):
        raise ValueError(f"{scenario.path}: the grid lists a point twice "
                         "(repeated speed, seed, spectrum or variant)")
    return points


def check_point(values: dict, point: RunPoint) -> None:
    """Check a grid point's inputs without simulating (for ``validate``).

    Raises
    ------
    ValueError
        For a speed <= 0, a bad coach or suspension parameter, or a run too
        short for the ride metrics.
    """
    coach_parameters(values["vehicle"], values["element"])
    next(s for s in secondary_variants(values["secondary"])
         if s.variant == point.variant)
    if not point.speed > 0:
        raise ValueError(f"speed={point.speed * 3.6:g} km/h is invalid; allowed: "
                         "speed > 0")
    run = values["run"]
    duration = run["distance"] / point.speed
    if duration - run["run_in"] < 5.0:
        raise ValueError(
            f"{run['distance']:g} m at {point.speed * 3.6:g} km/h last "
            f"{duration:.1f} s; with a {run['run_in']:g} s run-in, less than the "
            "5 s the ride metrics need")
    if run["output_step"] > 5e-3 + 1e-12:
        raise ValueError(f"output_step={run['output_step']:g} s is too coarse for "
                         "the ride metrics; allowed: <= 5 ms (200 Hz)")


def run_point(values: dict, point: RunPoint, base_dir: str | None = None,
              progress=None):
    """Simulate one grid point and rate it.

    Parameters
    ----------
    values : dict
        Resolved scenario values ({section: {key: value}}).
    point : RunPoint
        Which run.
    base_dir : str, optional
        Folder the scenario file is in (for a relative profile file).
    progress : callable, optional
        Called with the fraction simulated, about a hundred times.

    Returns
    -------
    tuple
        (VehicleResponse, RideMetrics, CoachParameters, SecondarySuspension).
    """
    from vehicle.model import simulate
    from vehicle.ride import evaluate_ride

    params = coach_parameters(values["vehicle"], values["element"])
    secondary = next(s for s in secondary_variants(values["secondary"])
                     if s.variant == point.variant)
    run = values["run"]
    step, out_step = run["time_step"], run["output_step"]
    duration = math.floor(run["distance"] / point.speed / out_step) * out_step
    profile = track_profile(values["track"], point.spectrum, point.seed,
                            run["distance"] + 1.0, base_dir)
    response = simulate(params, secondary, profile, point.speed, duration,
                        time_step=step, output_step=out_step, progress=progress)
    metrics = evaluate_ride(response, run["run_in"], dict(values["limits"]))
    return response, metrics, params, secondary


def metrics_row(point: RunPoint, metrics, wall_time: float) -> dict:
    """A table row: the point, its metrics and the wall time."""
    return {**point.as_dict(), "status": "ok", "error": "", **metrics.flat(),
            "wall_time": wall_time}


def _require_single(scenario: Scenario, points):
    if len(points) != 1:
        raise ValueError(
            f"{scenario.path}: a 'ride' scenario runs one point, this one lists "
            f"{len(points)} (speeds x seeds x spectra x variants); use kind "
            "'comparison' or 'sweep' for lists"
        )


def _table_text(rows: list[dict]) -> str:
    buffer = io.StringIO()
    names = list(dict.fromkeys(k for row in rows for k in row))
    writer = csv.DictWriter(buffer, fieldnames=names)
    writer.writeheader()
    writer.writerows(rows)
    return buffer.getvalue()


def write_table(path: Path, rows: list[dict]) -> None:
    """Write rows as CSV atomically (columns: the union of the rows' keys)."""
    atomic_write_text(path, _table_text(rows))


def write_timeseries(path: Path, response) -> None:
    """The time series as CSV, header "name [unit]", full precision.

    ``pandas.read_csv(path)`` or ``numpy.genfromtxt(path, delimiter=",",
    names=True)`` opens it in one line.
    """
    _write_columns(path, response.columns())


def _write_columns(path: Path, columns: dict) -> None:
    """Equal-length columns as CSV, header from the keys, full precision."""
    import numpy as np

    buffer = io.StringIO()
    np.savetxt(buffer, np.column_stack(list(columns.values())), delimiter=",",
               fmt="%.17g", header=",".join(columns), comments="")
    atomic_write_text(path, buffer.getvalue())


def write_psd(path: Path, response, run_in: float) -> None:
    """Welch PSDs after the run-in: carbody accelerations and modal coordinates.

    Columns "frequency [Hz]", "acceleration_centre [(m/s^2)^2/Hz]", ...,
    "bounce [m^2/Hz]", "pitch [rad^2/Hz]", "bending [m^2/Hz]".
    """
    from vehicle.comfort import response_psd

    late = response.after(response.time[0] + run_in)
    fs = late.sample_rate
    columns = {}
    for name, unit in (("acceleration_centre", "(m/s^2)^2/Hz"),
                       ("acceleration_front", "(m/s^2)^2/Hz"),
                       ("acceleration_rear", "(m/s^2)^2/Hz"),
                       ("bounce", "m^2/Hz"), ("pitch", "rad^2/Hz"),
                       ("bending", "m^2/Hz")):
        f, g = response_psd(getattr(late, name), fs)
        columns.setdefault("frequency [Hz]", f)
        columns[f"{name} [{unit}]"] = g
    _write_columns(path, columns)


def _base_dir(scenario: Scenario):
    return str(scenario.path.parent) if scenario.path else None


def run_ride(scenario: Scenario, out: Path, progress: bool = True) -> dict:
    """Run a ``ride`` scenario: one run, every output."""
    from vehicle.frequency_domain import acceleration_spectrum

    from . import ride_figures

    points = grid(scenario)
    _require_single(scenario, points)
    point = points[0]
    bar = Progress(100, f"simulating {point.key}", progress)
    start = time.perf_counter()
    response, metrics, params, secondary = run_point(
        scenario.values, point, _base_dir(scenario),
        progress=lambda fraction: bar.step(f"{fraction:.0%}"))
    wall = time.perf_counter() - start
    write_timeseries(out / "timeseries.csv", response)
    write_psd(out / "psd.csv", response, scenario.section("run")["run_in"])
    track = scenario.section("track")
    fd = acceleration_spectrum(params, secondary, point.spectrum, point.speed,
                               (track["band_min"], track["band_max"]))
    figures = ride_figures.ride_figures(out, response, metrics,
                                        scenario.section("run")["run_in"], fd)
    row = metrics_row(point, metrics, wall)
    data = {"point": point.as_dict(), "metrics": metrics.flat(),
            "secondary": secondary.describe(params),
            "frequency_domain_rms": fd.rms, "wall_time": wall,
            "units": _METRIC_UNITS, "figures": figures}
    write_json(out / "metrics.json", data)
    _ride_report(out, scenario, point, metrics, secondary.describe(params), fd,
                 wall, figures)
    return row


_METRIC_UNITS = {
    "rms_*": "m/s^2", "n_mvz_*": "-", "wz_*": "-", "max_filtered_*": "m/s^2",
    "rms_filtered_*": "m/s^2", "limits_*": "m/s^2", "bounce_peak": "Hz",
    "bending_peak": "Hz", "bounce_rms": "m", "pitch_rms": "rad",
    "bending_rms": "m", "element_compression_max": "m", "element_force_rms": "N",
    "duration": "s", "speed": "m/s", "speed_kmh": "km/h", "wall_time": "s",
}


def _ride_report(out, scenario, point, m, secondary, fd, wall, figures):
    lines = [
        f"# {scenario.name}",
        "",
        scenario.section("scenario")["description"].strip(),
        "",
        f"- track: {point.spectrum}, seed {point.seed}, "
        f"{scenario.section('run')['distance']:g} m",
        f"- speed: {point.speed * 3.6:.1f} km/h",
        f"- secondary: {secondary}",
        f"- evaluated: {m.duration:.1f} s after a {scenario.section('run')['run_in']:g}"
        f" s run-in; simulation wall time {wall:.2f} s",
        "",
        "| carbody point | rms [m/s^2] | 0.4-10 Hz rms [m/s^2] | 0.4-10 Hz max "
        "[m/s^2] | N_MVZ [-] | comfort | Sperling Wz [-] | within limits |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for p in ("front", "centre", "rear"):
        lines.append(
            f"| {p} | {m.rms[p]:.3f} | {m.rms_filtered[p]:.3f} | "
            f"{m.max_filtered[p]:.3f} | {m.n_mvz[p]:.2f} | {m.comfort_class[p]} | "
            f"{m.wz[p]:.2f} | {'yes' if m.passes[p] else 'NO'} |")
    lines += [
        "",
        f"Limits: rms {m.limits['rms']:g} m/s^2, max {m.limits['max']:g} m/s^2. "
        f"Verdict: {'PASS' if m.all_pass else 'FAIL'}.",
        "",
        f"Modal peaks: carbody bounce/pitch {m.bounce_peak:.2f} Hz, bending "
        f"{m.bending_peak:.2f} Hz. Secondary element compression up to "
        f"{m.element_compression_max * 1e3:.1f} mm.",
        "",
        "Frequency-domain estimate (linearised, equivalent-linear elements): rms "
        + ", ".join(f"{k} {v:.3f} m/s^2" for k, v in fd.rms.items()) + ".",
        "",
        "N_MVZ uses consecutive 5-s blocks; EN 12299 asks for 5 min of running "
        "(60 blocks), so a shorter run gives a less stable 95th percentile.",
        "",
        "Figures: " + ", ".join(f"`{f}`" for f in figures),
    ]
    atomic_write_text(out / "report.md", "\n".join(lines) + "\n")


def run_comparison(scenario: Scenario, out: Path, progress: bool = True) -> dict:
    """Run a ``comparison`` scenario: variants side by side at each speed."""
    from . import ride_figures
    from .runner import Progress

    points = grid(scenario)
    bar = Progress(len(points), "comparison", progress)
    rows, responses = [], {}
    for point in points:
        start = time.perf_counter()
        response, metrics, _, _ = run_point(scenario.values, point,
                                            _base_dir(scenario))
        rows.append(metrics_row(point, metrics, time.perf_counter() - start))
        responses[point] = (response, metrics)
        bar.step(point.key)
    write_table(out / "comparison.csv", rows)
    figures = ride_figures.comparison_figures(out, responses,
                                              scenario.section("run")["run_in"])
    differences = _differences(rows)
    write_json(out / "metrics.json", {"rows": rows, "differences": differences,
                                      "units": _METRIC_UNITS, "figures": figures})
    _comparison_report(out, scenario, rows, differences, figures)
    return {"rows": rows}


_COMPARED = ("rms_centre", "rms_front", "n_mvz_centre", "n_mvz_front", "wz_centre",
             "max_filtered_front", "rms_filtered_front", "element_force_rms")


def _differences(rows: list[dict]) -> list[dict]:
    """Each variant against the nonlinear one at the same speed and track, in %."""
    out = []
    for row in rows:
        if row["variant"] == "nonlinear":
            continue
        base = next((r for r in rows if r["variant"] == "nonlinear"
                     and r["speed"] == row["speed"] and r["seed"] == row["seed"]
                     and r["spectrum"] == row["spectrum"]), None)
        if base is None:
            continue
        out.append({"speed_kmh": row["speed_kmh"], "variant": row["variant"],
                    **{f"{k}_percent": 100.0 * (row[k] / base[k] - 1.0)
                       for k in _COMPARED}})
    return out


def _comparison_report(out, scenario, rows, differences, figures):
    lines = [f"# {scenario.name}", "",
             scenario.section("scenario")["description"].strip(), "",
             "| speed [km/h] | variant | rms centre [m/s^2] | rms front [m/s^2] | "
             "N_MVZ centre | N_MVZ front | Wz centre | max front 0.4-10 Hz "
             "[m/s^2] | element force rms [N] |",
             "|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append(
            f"| {r['speed_kmh']:.0f} | {r['variant']} | {r['rms_centre']:.3f} | "
            f"{r['rms_front']:.3f} | {r['n_mvz_centre']:.2f} | "
            f"{r['n_mvz_front']:.2f} | {r['wz_centre']:.2f} | "
            f"{r['max_filtered_front']:.3f} | {r['element_force_rms']:.0f} |")
    lines += ["", "## Differences against the nonlinear secondary", ""]
    for d in differences:
        lines.append(
            f"- {d['speed_kmh']:.0f} km/h, {d['variant']}: carbody rms centre "
            f"{d['rms_centre_percent']:+.1f} %, front {d['rms_front_percent']:+.1f} %;"
            f" N_MVZ centre {d['n_mvz_centre_percent']:+.1f} %, front "
            f"{d['n_mvz_front_percent']:+.1f} %; Wz centre "
            f"{d['wz_centre_percent']:+.1f} %; element force rms "
            f"{d['element_force_rms_percent']:+.1f} %.")
    lines += ["", "Figures: " + ", ".join(f"`{f}`" for f in figures)]
    atomic_write_text(out / "report.md", "\n".join(lines) + "\n")
