"""Views of a coach run drawn on matplotlib axes.

Every function draws on the axes it is given and returns them; none creates
a figure except :func:`draw` when it is given no axes, and none changes
matplotlib's backend. The figures a scenario run writes are made of these
views (:mod:`railride.scenarios.output.figures`), and so is
:meth:`VehicleResponse.plot <railride.vehicle.response.VehicleResponse.plot>`.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .linear.equations import CARBODY_POINTS
from .ride.comfort import continuous_comfort, response_psd
from .ride.weighting import WEIGHTINGS

__all__ = ["POINT_COLORS", "VARIANT_COLORS", "VIEWS", "draw", "draw_accelerations",
           "draw_modal", "draw_hysteresis", "draw_bogies", "draw_psd",
           "draw_comfort", "envelope", "plain_log_labels", "ENVELOPE_POINTS"]

#: Colour of each carbody point in every figure.
POINT_COLORS = {"front": "tab:red", "centre": "tab:blue", "rear": "tab:green"}
#: Colour of each secondary suspension variant in overlays.
VARIANT_COLORS = {"nonlinear": "black", "linear": "tab:orange",
                  "equivalent-linear": "tab:purple"}


def _late(response, run_in: float):
    return response.after(response.time[0] + run_in) if run_in > 0 else response


#: Samples a time history is drawn with at most: a figure is a few thousand
#: pixels wide, so more samples add drawing time, never detail.
ENVELOPE_POINTS = 4000


def envelope(t, y, points: int = ENVELOPE_POINTS):
    """A long time history as drawn: each bin's minimum and maximum, in order.

    Parameters
    ----------
    t, y : array_like
        Times and values, equal length.
    points : int
        At most this many samples are returned (>= 4).

    Returns
    -------
    tuple of numpy.ndarray
        ``(t, y)`` unchanged when short enough; else, for each of
        ``points // 2`` bins of consecutive samples, the samples of its
        minimum and its maximum, in time order. Every peak of the record is
        kept, so the line drawn covers what the full record's would.
    """
    t, y = np.asarray(t), np.asarray(y, dtype=float)
    if y.size <= max(points, 4):
        return t, y
    width = -(-y.size // max(points // 2, 2))  # samples per bin
    bins = -(-y.size // width)  # the last bin holds at least one sample
    blocks = np.full(bins * width, np.nan)
    blocks[:y.size] = y
    blocks = blocks.reshape(bins, width)
    start = np.arange(bins) * width
    keep = np.unique(np.concatenate([start + np.nanargmin(blocks, axis=1),
                                     start + np.nanargmax(blocks, axis=1)]))
    return t[keep], y[keep]


def plain_log_labels(axis) -> None:
    """Label a log axis 1e-05, 1e-04, ... (plain text, no minor-tick labels)."""
    from matplotlib.ticker import LogFormatter, NullFormatter

    axis.set_major_formatter(LogFormatter(labelOnlyBase=True))
    axis.set_minor_formatter(NullFormatter())


def draw_accelerations(ax, response, run_in: float = 0.0, points=CARBODY_POINTS):
    """Carbody vertical acceleration against time at the rated points."""
    for point in points:
        ax.plot(*envelope(response.time, response.acceleration(point)), lw=0.6,
                color=POINT_COLORS[point], label=point)
    if run_in > 0:
        ax.axvspan(response.time[0], response.time[0] + run_in, color="0.9",
                   label="run-in (not rated)")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("carbody acceleration [m/s²]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8, loc="upper right")
    return ax


def draw_modal(ax, response, run_in: float = 0.0):
    """Carbody bounce [mm], pitch [mrad] and bending [mm] against time."""
    late = _late(response, run_in)
    ax.plot(*envelope(late.time, late.bounce * 1e3), lw=0.7, label="bounce [mm]")
    ax.plot(*envelope(late.time, late.pitch * 1e3), lw=0.7, label="pitch [mrad]")
    ax.plot(*envelope(late.time, late.bending * 1e3), lw=0.7, label="bending [mm]")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("carbody modal coordinates")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def draw_hysteresis(ax, response, run_in: float = 0.0, elements=None, color=None,
                    label=None):
    """Secondary element force [kN] against compression [mm] in the vehicle.

    Elements whose loops are the same, sample for sample (the two of a
    bogie in the vertical model), are drawn once and named together
    ("front_1 = front_2"): drawn apart, the second hid the first.

    Parameters
    ----------
    elements : sequence of str, optional
        Element names (default all); ``label`` replaces the element names.
    """
    late = _late(response, run_in)
    loops: list[tuple[list[str], np.ndarray, np.ndarray]] = []
    for name, z, force in zip(late.element_names, late.element_compression,
                              late.element_force, strict=True):
        if elements is not None and name not in elements:
            continue
        same = next((loop for loop in loops if np.array_equal(loop[1], z)
                     and np.array_equal(loop[2], force)), None)
        if same is not None:
            same[0].append(name)
        else:
            loops.append(([name], z, force))
    for names, z, force in loops:
        ax.plot(z * 1e3, force / 1e3, lw=0.5, color=color,
                label=label or " = ".join(names))
    ax.set_xlabel("element compression [mm]")
    ax.set_ylabel("element force [kN]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def draw_bogies(ax, response, run_in: float = 0.0):
    """Bogie bounce [mm] against time."""
    late = _late(response, run_in)
    for side, z in zip(("front", "rear"), late.bogie_bounce, strict=True):
        ax.plot(*envelope(late.time, z * 1e3), lw=0.8, label=f"{side} bogie")
    ax.set_xlabel("time [s]")
    ax.set_ylabel("bogie bounce [mm]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


def hold_empty_log(ax, decades: float) -> None:
    """Give a log y-axis a range where nothing drawn on it is positive.

    A level rail's run responds with zeros, which a log scale cannot show:
    matplotlib warned "Data has no positive values" at every autoscale (and
    the command line passed it on as railride's). The range is then
    ``decades`` below 1; an axis with positive data is left to autoscale.
    """
    if not any(np.any(np.asarray(line.get_ydata(), dtype=float) > 0)
               for line in ax.get_lines()):
        ax.set_autoscaley_on(False)  # before the limits: no autoscale to warn
        ax.set_ylim(10.0 ** -decades, 1.0)


def draw_psd(ax, response, run_in: float = 0.0, points=CARBODY_POINTS,
             spectrum=None, weighting: bool = False, label: str | None = None,
             color=None, f_max: float = 20.0, decades: float = 7.0):
    """Carbody acceleration PSDs (Welch) after the run-in.

    Parameters
    ----------
    spectrum : AccelerationSpectrum, optional
        The frequency-domain estimate, drawn dashed beside each point.
    weighting : bool
        Draw |Wb|^2 (EN 12299) on a second axis.
    label, color : optional
        One label and colour for every point (for overlays of runs).
    f_max : float
        Upper frequency shown [Hz].
    decades : float
        Decades of PSD shown below the top.
    """
    late = _late(response, run_in)
    fs = late.sample_rate
    for point in points:
        f, g = response_psd(late.acceleration(point), fs)
        ax.semilogy(f, g, lw=1.0, color=color or POINT_COLORS[point],
                    label=label or f"{point} (Exudyn)")
        if spectrum is not None:
            ax.semilogy(spectrum.frequency, spectrum.psd[point], "--", lw=0.8,
                        color=POINT_COLORS[point],
                        label=f"{point} (frequency domain, linearised)")
    hold_empty_log(ax, decades)
    ax.set_xlim(0, f_max)
    top = ax.get_ylim()[1]
    ax.set_ylim(top * 10.0 ** -decades, top)
    plain_log_labels(ax.yaxis)
    ax.set_xlabel("frequency [Hz]")
    ax.set_ylabel("acceleration PSD [(m/s²)²/Hz]")
    ax.grid(alpha=0.3, which="both")
    handles, labels = ax.get_legend_handles_labels()
    if weighting:
        twin = ax.twinx()
        fw = np.linspace(0.05, f_max, 400)
        twin.plot(fw, WEIGHTINGS["Wb"].magnitude(fw) ** 2, color="0.4", lw=1.2,
                  label="|Wb|² (EN 12299)")
        twin.set_ylabel("|Wb|² [-]")
        twin.set_ylim(0, 1.2)
        more = twin.get_legend_handles_labels()
        handles, labels = handles + more[0], labels + more[1]
    ax.legend(handles, labels, fontsize=7, loc="lower left")
    return ax


def draw_comfort(ax, response, n_mvz: dict, run_in: float = 0.0):
    """EN 12299 continuous comfort Cc_z(t) of each point, with a_ZP95 dotted."""
    fs = response.sample_rate
    for point in CARBODY_POINTS:
        t, cc = continuous_comfort(response.acceleration(point), fs)
        keep = t >= run_in + 5.0  # 5-s windows entirely after the run-in
        ax.plot(response.time[0] + t[keep], cc[keep], color=POINT_COLORS[point],
                lw=1.0, label=f"{point}: N_MVZ {n_mvz[point]:.2f}")
        ax.axhline(n_mvz[point] / 6, color=POINT_COLORS[point], ls=":", lw=0.8)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("Cc_z, Wb-weighted 5-s rms [m/s²]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    return ax


#: What :meth:`VehicleResponse.plot` can draw, and the function that draws it.
VIEWS = {"acceleration": draw_accelerations, "modal": draw_modal,
         "hysteresis": draw_hysteresis, "bogie": draw_bogies, "psd": draw_psd}


def draw(response, ax=None, what: str = "acceleration", run_in: float = 0.0):
    """Draw the view ``what`` of a run on ``ax`` (new pyplot axes if None)."""
    if what not in VIEWS:
        raise InputError(f"unknown view {what!r}; allowed: " + ", ".join(VIEWS))
    if ax is None:
        import matplotlib.pyplot as plt

        _, ax = plt.subplots(figsize=(9, 4.5))
    VIEWS[what](ax, response, run_in=run_in)
    ax.set_title(f"{response.variant} secondary, {response.speed * 3.6:.0f} km/h",
                 fontsize=9)
    return ax
