"""What a line run folder holds besides its record and ``timeseries.h5``.

``sections.csv`` (one row per section, units in the header), ``hot_spots.csv``
(the worst sections), ``comfort.csv`` (Cc(t) every second with its chainage),
``metrics.json``, ``chainage.png`` and ``report.md``. The figure draws one
value per section and Cc once a second: a 300 km line is 600 sections of
500 m and 7 000 Cc values, readable at any length, never a point per sample.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .files import atomic_write_text, write_json
from .tables import write_columns, write_table

__all__ = ["write_line", "chainage_figure"]

_POINTS = ("centre", "front", "rear")
_COLOURS = {"centre": "C0", "front": "C1", "rear": "C2"}


def _with_units(rows: list[dict]) -> list[dict]:
    from ..run.line import section_units

    return [{f"{k} [{u}]": row[k] for k, u in section_units(row).items()}
            for row in rows]


def write_line(out: Path, scenario, survey) -> None:
    """Tables, figure, metrics and report of a line run."""
    write_table(out / "sections.csv", _with_units(survey.sections))
    write_table(out / "hot_spots.csv", _with_units(survey.hot_spots))
    comfort = survey.comfort
    write_columns(out / "comfort.csv", {
        "time [s]": comfort["time"], "chainage [m]": comfort["chainage"],
        **{f"cc_{p} [m/s^2]": comfort[p] for p in _POINTS}})
    figures = [chainage_figure(out / "chainage.png", survey)]
    files = ["timeseries.h5", "sections.csv", "hot_spots.csv", "comfort.csv",
             *figures] + (["timeseries.csv"] if (out / "timeseries.csv").exists()
                          else [])
    survey.files = {name: (out / name).stat().st_size for name in files}
    write_json(out / "metrics.json", {
        "totals": survey.totals, "limits": survey.limits,
        "speed": survey.speed, "variant": survey.variant,
        "pieces": survey.pieces, "events": survey.events,
        "sections": len(survey.sections),
        # a section without a 5-s block has no N_MVZ: null, not a bare NaN
        "hot_spots": [{k: None if isinstance(v, float) and not math.isfinite(v)
                       else v for k, v in row.items()} for row in survey.hot_spots],
        "wall_time": survey.wall_time, "simulation_time": survey.simulation_time,
        "files": survey.files,
        "units": {"totals": "rms, max: m/s^2; n_mvz: -; duration: s",
                  "pieces": "m", "wall_time": "s", "simulation_time": "s",
                  "files": "bytes", "speed": "m/s"}})
    line_report(out, scenario, survey, figures)


def chainage_figure(path: Path, survey) -> str:
    """Per-section maxima, rms, N_MVZ and D1 quality, and Cc(t), against chainage."""
    from .figures import new_figure, save_figure

    rows = survey.sections
    start = np.array([r["chainage_start"] for r in rows]) / 1e3
    end = np.array([r["chainage_end"] for r in rows]) / 1e3
    fig, axes = new_figure(5, 1, figsize=(11, 11), sharex=True)
    panels = (("max_filtered", "0.4-10 Hz max [m/s²]", survey.limits["max"]),
              ("rms_filtered", "0.4-10 Hz rms [m/s²]", survey.limits["rms"]),
              ("n_mvz", "N_MVZ per section [-]", None))
    contiguous = _contiguous(start, end)
    for ax, (key, label, limit) in zip(axes[:3], panels, strict=True):
        for p in _POINTS:
            y = np.array([r[f"{key}_{p}"] for r in rows])
            if contiguous:
                ax.stairs(y, np.concatenate([start[:1], end]), color=_COLOURS[p],
                          label=p, baseline=None)
            else:
                ax.plot(0.5 * (start + end), y, ".", ms=3, color=_COLOURS[p],
                        label=p)
        if limit is not None:
            ax.axhline(limit, color="k", ls="--", lw=1, label="limit")
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].legend(loc="upper right", ncol=4, fontsize=8)
    for spot in survey.hot_spots:
        axes[0].axvspan(spot["chainage_start"] / 1e3, spot["chainage_end"] / 1e3,
                        color="r", alpha=0.15, lw=0)
    cc = survey.comfort
    for p in _POINTS:
        axes[3].plot(cc["chainage"] / 1e3, cc[p], color=_COLOURS[p], lw=0.6, label=p)
    axes[3].set_ylabel("Cc_z(t), 5 s [m/s²]")
    axes[3].grid(alpha=0.3)
    quality = np.array([r["quality_d1"] for r in rows]) * 1e3
    if contiguous:
        axes[4].stairs(quality, np.concatenate([start[:1], end]), color="k",
                       baseline=None)
    else:
        axes[4].plot(0.5 * (start + end), quality, "k.", ms=3)
    axes[4].set_ylabel("D1 level sd [mm]")
    axes[4].set_xlabel("chainage [km] (carbody centre)")
    axes[4].grid(alpha=0.3)
    for a, _ in survey.pieces[1:]:
        for ax in axes:
            ax.axvline(a / 1e3, color="0.5", lw=0.8)
    fig.suptitle(f"ride along the line at {survey.speed * 3.6:.0f} km/h, "
                 f"{survey.variant} secondary; shaded: the "
                 f"{len(survey.hot_spots)} hot spots", fontsize=10)
    return save_figure(fig, path)


def _contiguous(start, end) -> bool:
    return start.size > 0 and bool(np.allclose(start[1:], end[:-1]))


def _fmt(x: float, digits: int = 3) -> str:
    return "-" if not math.isfinite(x) else f"{x:.{digits}f}"


def line_report(out: Path, scenario, survey, figures: list[str]) -> None:
    """``report.md`` of a line run."""
    t = survey.totals
    km = sum(b - a for a, b in survey.pieces) / 1e3
    lines = [
        f"# {scenario.name}",
        "",
        scenario.section("scenario")["description"].strip(),
        "",
        f"- line: {km:.1f} km in {len(survey.pieces)} piece(s) "
        + ", ".join(f"{a / 1e3:.3f}-{b / 1e3:.3f} km" for a, b in survey.pieces),
        f"- speed: {survey.speed * 3.6:.1f} km/h, {survey.variant} secondary",
        f"- rated: {t['duration']:.0f} s after the run-in of each piece, "
        f"{len(survey.sections)} sections of "
        f"{scenario.section('line')['section_length']:g} m",
        f"- wall time {survey.wall_time:.1f} s, of which the solver "
        f"{survey.simulation_time:.1f} s "
        f"({survey.wall_time / max(survey.simulation_time, 1e-9):.2f} x)",
        "",
        "## The whole line",
        "",
        "| carbody point | rms [m/s^2] | 0.4-10 Hz rms [m/s^2] | 0.4-10 Hz max "
        "[m/s^2] | N_MVZ [-] | comfort | within limits |",
        "|---|---|---|---|---|---|---|",
    ]
    for p in ("front", "centre", "rear"):
        lines.append(f"| {p} | {t['rms'][p]:.3f} | {t['rms_filtered'][p]:.3f} | "
                     f"{t['max_filtered'][p]:.3f} | {t['n_mvz'][p]:.2f} | "
                     f"{t['comfort_class'][p]} | "
                     f"{'yes' if t['passes'][p] else 'NO'} |")
    lines += [
        "",
        f"Limits: rms {survey.limits['rms']:g} m/s^2, max {survey.limits['max']:g} "
        f"m/s^2. N_MVZ rests on {t['n_mvz_blocks']} consecutive 5-s blocks; the "
        "maxima are the exact 0.15/99.85 % order statistics of every rated "
        "sample.",
        "",
        "## Hot spots (largest 0.4-10 Hz maximum)",
        "",
        "| chainage [km] | max centre / front / rear [m/s^2] | rms centre "
        "[m/s^2] | N_MVZ centre [-] | 5-s blocks | D1 sd [mm] |",
        "|---|---|---|---|---|---|",
    ]
    for r in survey.hot_spots:
        lines.append(
            f"| {r['chainage_start'] / 1e3:.3f}-{r['chainage_end'] / 1e3:.3f} | "
            + " / ".join(_fmt(r[f"max_filtered_{p}"]) for p in _POINTS)
            + f" | {_fmt(r['rms_filtered_centre'])} | {_fmt(r['n_mvz_centre'], 2)} | "
            f"{r['blocks']} | {_fmt(r['quality_d1'] * 1e3, 2)} |")
    lines += [""]
    if survey.events:
        lines += ["## The geometry as measured", "",
                  *[f"- {e}" for e in survey.events], ""]
    lines += [
        "A section's N_MVZ is 6 times the 95th percentile of the 5-s blocks whose "
        "middle lies in it (EN 12299 rates 5 minutes, 60 blocks: a section's "
        "value rests on the few blocks listed, and is for locating, not for "
        "rating). D1: the standard deviation of the longitudinal level "
        "band-passed 3-25 m over the section (EN 13848's band; the filter is "
        "railride's, see the documentation).",
        "",
        "Time series: `timeseries.h5` (HDF5; `railride.read_timeseries(path)` or "
        "`h5py.File(path)['timeseries/acceleration_centre'][:]`).",
        "",
        "Figures: " + ", ".join(f"`{f}`" for f in figures),
        "",
        "References: `references.md`.",
    ]
    atomic_write_text(out / "report.md", "\n".join(lines) + "\n")
