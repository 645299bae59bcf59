"""Figures of the coach scenarios: time series, PSDs, loops, modal responses."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from vehicle.comfort import continuous_comfort, response_psd
from vehicle.ride import POINTS
from vehicle.weighting import WEIGHTINGS

from .element_figures import plt, save_figure

__all__ = ["ride_figures", "comparison_figures", "sweep_figures"]

_POINT_COLORS = {"front": "tab:red", "centre": "tab:blue", "rear": "tab:green"}
_VARIANT_COLORS = {"nonlinear": "black", "linear": "tab:orange",
                   "equivalent-linear": "tab:purple"}


def _late(response, run_in):
    return response.after(response.time[0] + run_in)


def ride_figures(out: Path, response, metrics, run_in: float, fd=None) -> list[str]:
    """Accelerations, PSDs (Wb overlay), in-vehicle loops, modal responses."""
    late = _late(response, run_in)
    fs = response.sample_rate
    names = []

    fig, axes = plt.subplots(3, 1, figsize=(10, 7), sharex=True)
    for ax, (point, field) in zip(axes, POINTS.items(), strict=True):
        ax.plot(response.time, getattr(response, field), lw=0.6,
                color=_POINT_COLORS[point])
        ax.axvspan(response.time[0], response.time[0] + run_in, color="0.9",
                   label="run-in (not rated)")
        ax.set_ylabel(f"{point} [m/s$^2$]")
        ax.grid(alpha=0.3)
        ax.set_title(f"{point}: rms {metrics.rms[point]:.3f} m/s$^2$, "
                     f"N_MVZ {metrics.n_mvz[point]:.2f}, Wz {metrics.wz[point]:.2f}",
                     fontsize=9)
    axes[0].legend(fontsize=8, loc="upper right")
    axes[-1].set_xlabel("time [s]")
    fig.suptitle("carbody vertical acceleration")
    fig.tight_layout()
    names.append(save_figure(fig, out / "accelerations.png"))

    fig, ax = plt.subplots(figsize=(9, 5))
    for point, field in POINTS.items():
        f, g = response_psd(getattr(late, field), fs)
        ax.semilogy(f, g, color=_POINT_COLORS[point], lw=1.0,
                    label=f"{point} (Exudyn)")
        if fd is not None:
            ax.semilogy(fd.frequency, fd.psd[point], "--", color=_POINT_COLORS[point],
                        lw=0.8, label=f"{point} (frequency domain, linearised)")
    ax.set_xlim(0, 20)
    top = ax.get_ylim()[1]
    ax.set_ylim(top * 1e-7, top)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("acceleration PSD [(m/s$^2$)$^2$/Hz]")
    ax.grid(alpha=0.3, which="both")
    for freq, label in ((metrics.bounce_peak, "bounce/pitch"),
                        (metrics.bending_peak, "bending")):
        ax.axvline(freq, color="0.5", ls=":", lw=1)
        ax.text(freq, ax.get_ylim()[1], f" {label}\n {freq:.2f} Hz", va="top",
                fontsize=8)
    twin = ax.twinx()
    fw = np.linspace(0.05, 20, 400)
    twin.plot(fw, WEIGHTINGS["Wb"].magnitude(fw) ** 2, color="0.4", lw=1.2,
              label="|Wb|$^2$ (EN 12299)")
    twin.set_ylabel("|Wb|$^2$ [-]")
    twin.set_ylim(0, 1.2)
    lines = ax.get_legend_handles_labels()
    more = twin.get_legend_handles_labels()
    ax.legend(lines[0] + more[0], lines[1] + more[1], fontsize=7, loc="lower left")
    ax.set_title("carbody acceleration PSD with the Wb weighting")
    fig.tight_layout()
    names.append(save_figure(fig, out / "psd.png"))

    fig, ax = plt.subplots(figsize=(7, 5))
    for name, z, force in zip(late.element_names, late.element_compression,
                              late.element_force, strict=True):
        ax.plot(z * 1e3, force / 1e3, lw=0.5, label=name)
    ax.set_xlabel("element compression [mm]")
    ax.set_ylabel("element force [kN]")
    ax.set_title(f"secondary elements in the vehicle ({response.variant})")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    names.append(save_figure(fig, out / "hysteresis.png"))

    fig, ax = plt.subplots(figsize=(9, 4.2))
    for point, field in POINTS.items():
        t, cc = continuous_comfort(getattr(response, field), fs)
        keep = t >= run_in + 5.0  # 5-s windows entirely after the run-in
        ax.plot(response.time[0] + t[keep], cc[keep], color=_POINT_COLORS[point],
                lw=1.0, label=f"{point}: N_MVZ {metrics.n_mvz[point]:.2f}")
        ax.axhline(metrics.n_mvz[point] / 6, color=_POINT_COLORS[point], ls=":",
                   lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("Cc_z, Wb-weighted 5-s rms [m/s$^2$]")
    ax.set_title("EN 12299 continuous comfort (dotted: a_ZP95 = N_MVZ / 6)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    names.append(save_figure(fig, out / "comfort.png"))

    fig, axes = plt.subplots(2, 1, figsize=(9, 6))
    axes[0].plot(late.time, late.bounce * 1e3, lw=0.7, label="bounce [mm]")
    axes[0].plot(late.time, late.pitch * 1e3, lw=0.7, label="pitch [mrad]")
    axes[0].plot(late.time, late.bending * 1e3, lw=0.7, label="bending [mm]")
    axes[0].set_xlabel("time [s]")
    axes[0].legend(fontsize=8)
    axes[0].grid(alpha=0.3)
    for name, label in (("bounce", "bounce"), ("pitch", "pitch"),
                        ("bending", "bending")):
        f, g = response_psd(getattr(late, name), fs)
        axes[1].semilogy(f, g, lw=0.9, label=label)
    axes[1].set_xlim(0, 15)
    top = axes[1].get_ylim()[1]
    axes[1].set_ylim(top * 1e-9, top)
    axes[1].set_xlabel("frequency [Hz]")
    axes[1].set_ylabel("PSD [m$^2$/Hz], [rad$^2$/Hz]")
    axes[1].legend(fontsize=8)
    axes[1].grid(alpha=0.3, which="both")
    fig.suptitle("carbody modal coordinates")
    fig.tight_layout()
    names.append(save_figure(fig, out / "modal.png"))
    return names


def comparison_figures(out: Path, responses: dict, run_in: float) -> list[str]:
    """Overlaid PSDs and loops per speed, and metrics against speed."""
    names = []
    speeds = sorted({p.speed for p in responses})
    fig, axes = plt.subplots(len(speeds), 2, figsize=(11, 3.6 * len(speeds)),
                             squeeze=False)
    for row, speed in enumerate(speeds):
        for point, (response, _) in responses.items():
            if point.speed != speed:
                continue
            late = _late(response, run_in)
            fs = response.sample_rate
            color = _VARIANT_COLORS.get(point.variant, None)
            for col, field in enumerate(("acceleration_centre",
                                         "acceleration_front")):
                f, g = response_psd(getattr(late, field), fs)
                axes[row, col].semilogy(f, g, lw=0.9, color=color,
                                        label=point.variant)
        for col, where in enumerate(("centre", "above front pivot")):
            ax = axes[row, col]
            ax.set_xlim(0, 20)
            top = ax.get_ylim()[1]
            ax.set_ylim(top * 1e-10, top)
            ax.set_title(f"{speed * 3.6:.0f} km/h, carbody {where}", fontsize=9)
            ax.set_xlabel("frequency [Hz]")
            ax.set_ylabel("PSD [(m/s$^2$)$^2$/Hz]")
            ax.grid(alpha=0.3, which="both")
            ax.legend(fontsize=7)
    fig.tight_layout()
    names.append(save_figure(fig, out / "psd_overlay.png"))

    fig, axes = plt.subplots(1, len(speeds), figsize=(5.5 * len(speeds), 4.4),
                             squeeze=False)
    for col, speed in enumerate(speeds):
        ax = axes[0, col]
        for point, (response, _) in responses.items():
            if point.speed != speed:
                continue
            late = _late(response, run_in)
            ax.plot(late.element_compression[0] * 1e3, late.element_force[0] / 1e3,
                    lw=0.5, color=_VARIANT_COLORS.get(point.variant),
                    label=point.variant)
        ax.set_title(f"front element 1, {speed * 3.6:.0f} km/h", fontsize=9)
        ax.set_xlabel("compression [mm]")
        ax.set_ylabel("force [kN]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    names.append(save_figure(fig, out / "hysteresis_overlay.png"))

    if len(speeds) > 1:
        fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
        variants = list(dict.fromkeys(p.variant for p in responses))
        for variant in variants:
            pts = sorted((p for p in responses if p.variant == variant),
                         key=lambda p: p.speed)
            v = [p.speed * 3.6 for p in pts]
            color = _VARIANT_COLORS.get(variant)
            axes[0].plot(v, [responses[p][1].rms["centre"] for p in pts], "o-",
                         color=color, label=f"{variant}, centre")
            axes[0].plot(v, [responses[p][1].rms["front"] for p in pts], "s--",
                         color=color, label=f"{variant}, front")
            axes[1].plot(v, [responses[p][1].n_mvz["front"] for p in pts], "s--",
                         color=color, label=f"{variant}, front")
            axes[1].plot(v, [responses[p][1].n_mvz["centre"] for p in pts], "o-",
                         color=color, label=f"{variant}, centre")
        axes[0].set_ylabel("acceleration rms [m/s$^2$]")
        axes[1].set_ylabel("EN 12299 N_MVZ [-]")
        for ax in axes:
            ax.set_xlabel("speed [km/h]")
            ax.grid(alpha=0.3)
            ax.legend(fontsize=7)
        fig.tight_layout()
        names.append(save_figure(fig, out / "metrics_vs_speed.png"))
    return names


def sweep_figures(out: Path, rows: list[dict], limits: dict) -> list[str]:
    """Comfort and carbody statistics against speed, mean and range over seeds."""
    ok = [r for r in rows if r.get("status") == "ok"]
    if not ok:
        return []
    names = []
    groups = sorted({(r["spectrum"], r["variant"]) for r in ok})
    panels = (("n_mvz", "EN 12299 N_MVZ [-]", None),
              ("max_filtered", "0.4-10 Hz maximum [m/s$^2$]", limits["max"]),
              ("rms_filtered", "0.4-10 Hz rms [m/s$^2$]", limits["rms"]))
    for stem, title in (("comfort_vs_speed", "comfort"),
                        ("acceleration_statistics_vs_speed", "statistics")):
        chosen = panels[:1] if stem == "comfort_vs_speed" else panels[1:]
        fig, axes = plt.subplots(1, len(chosen) * 2,
                                 figsize=(5 * len(chosen) * 2, 4.4), squeeze=False)
        for k, (metric, ylabel, limit) in enumerate(chosen):
            for j, point in enumerate(("centre", "front")):
                ax = axes[0, 2 * k + j]
                for spectrum, variant in groups:
                    sel = [r for r in ok if r["spectrum"] == spectrum
                           and r["variant"] == variant]
                    speeds = sorted({r["speed_kmh"] for r in sel})
                    values = [[r[f"{metric}_{point}"] for r in sel
                               if r["speed_kmh"] == v] for v in speeds]
                    mean = [np.mean(x) for x in values]
                    line, = ax.plot(speeds, mean, "o-", ms=3,
                                    label=f"{spectrum}, {variant}")
                    ax.fill_between(speeds, [min(x) for x in values],
                                    [max(x) for x in values], alpha=0.15,
                                    color=line.get_color())
                if limit is not None:
                    ax.axhline(limit, color="red", ls="--", lw=1.2,
                               label=f"limit {limit:g}")
                ax.set_title(f"carbody {point}", fontsize=9)
                ax.set_xlabel("speed [km/h]")
                ax.set_ylabel(ylabel)
                ax.grid(alpha=0.3)
        axes[0, 0].legend(fontsize=6)
        fig.suptitle(f"homologation sweep: {title} (mean and range over seeds)")
        fig.tight_layout()
        names.append(save_figure(fig, out / f"{stem}.png"))
    return names
