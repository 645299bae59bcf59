"""Ride metrics of a record that arrives in blocks: a whole line at bounded memory.

A line run is solved in segments
(:func:`~railride.vehicle.exudyn.simulation.simulate_segments`) and nothing
of it is held whole. :class:`StreamedRide` takes the carbody
accelerations segment by segment and keeps only what the metrics need:

- the 0.4-10 Hz band-pass of :func:`~.comfort.band_pass`, continued from
  block to block with its filter state (:class:`SosStream`);
- the Wb weighting of :meth:`~.weighting.Weighting.apply`, the same taps
  convolved block by block (:class:`FilterStream`);
- per section of track (a stated length, on the chainage of the carbody
  centre): the 0.4-10 Hz rms and 0.15/99.85 % maximum, the EN 12299 N_MVZ
  from the 5-s blocks in it, how many blocks and seconds it rests on;
- over the whole line: the rms, the 0.4-10 Hz rms, N_MVZ from every 5-s block,
  and the continuous comfort Cc(t) every second;
- the 0.15/99.85 % maxima over the whole line need every sample: they are
  exact order statistics selected in two passes over the stored band-passed
  record (:func:`exact_percentiles`), never estimated from a subsample.

Every value equals :func:`~.evaluation.evaluate_ride`'s on the same record
held in memory, to round-off (tested); the blocks' filters are the in-memory
filters, continued.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from .comfort import CARBODY_LIMITS, _band_pass_sos, comfort_scale
from .weighting import WEIGHTINGS

__all__ = ["SosStream", "FilterStream", "StreamedRide", "SectionRecord",
           "line_totals", "exact_percentiles", "PERCENTILES"]

#: The percentiles of the band-passed acceleration whose larger magnitude is
#: EN 14363's maximum [%].
PERCENTILES = (0.15, 99.85)

_BLOCK = 5.0  # s, EN 12299 rms interval


class SosStream:
    """A second-order-sections filter continued from block to block.

    Started from rest, as :func:`scipy.signal.sosfilt` starts; the output
    of the blocks joined is the output of the record filtered at once.
    """

    def __init__(self, sos) -> None:
        self.sos = sos
        self.state = np.zeros((sos.shape[0], 2))

    def push(self, x) -> np.ndarray:
        """The filtered block [same unit as ``x``]."""
        from scipy.signal import sosfilt

        y, self.state = sosfilt(self.sos, np.asarray(x, dtype=float), zi=self.state)
        return y


class FilterStream:
    """A linear filter with taps at lags -L to L - 1, applied block by block.

    ``taps`` as :meth:`~.weighting.Weighting.taps` gives them (2 L values).
    An output needs L - 1 samples before it and L after it, so the output
    lags the input by L samples; :meth:`finish` treats the record as ended
    (zeros after it, as the in-memory filter does). Only the 2 L samples
    still needed are kept.
    """

    def __init__(self, taps) -> None:
        self.taps = np.asarray(taps, dtype=float)
        self.half = self.taps.size // 2
        self.buffer = np.zeros(self.half - 1)  # zeros before the record
        self.received = 0  # samples pushed
        self.done = 0  # outputs returned

    def push(self, x) -> np.ndarray:
        """The outputs now determined, in order, from the last one on."""
        from scipy.signal import fftconvolve

        x = np.asarray(x, dtype=float)
        self.buffer = np.concatenate([self.buffer, x])
        self.received += x.size
        ready = self.received - self.half  # outputs with their L samples after
        if ready <= self.done:
            return np.empty(0)
        # buffer[0] is sample done - L + 1; outputs done ... ready - 1 need
        # samples done - L + 1 ... ready - 1 + L
        needed = ready - self.done + 2 * self.half - 1
        out = fftconvolve(self.buffer[:needed], self.taps, mode="valid")
        self.buffer = self.buffer[ready - self.done:]
        self.done = ready
        return out

    def finish(self) -> np.ndarray:
        """The remaining outputs, the record ended (zeros after it)."""
        out = self.push(np.zeros(self.half))
        self.received -= self.half
        return out


@dataclass(frozen=True)
class SectionRecord:
    """The ride over one section of track.

    Attributes
    ----------
    index : int
        Section number along the line, from 0 [-].
    start, end : float
        Chainage of the stretch of the section the ride covers [m]: its ends,
        but where the rated record starts (after the run-in) or ends inside
        it, the carbody centre's chainage there.
    duration : float
        Time the carbody centre spent in it after the run-in [s].
    rms_filtered, max_filtered : dict
        0.4-10 Hz rms and 0.15/99.85 % maximum per carbody point [m/s^2].
    n_mvz : dict
        EN 12299 N_MVZ per point from the 5-s blocks whose middle is in the
        section (NaN if none) [-].
    blocks : int
        Number of those 5-s blocks [-].
    """

    index: int
    start: float
    end: float
    duration: float
    rms_filtered: dict
    max_filtered: dict
    n_mvz: dict
    blocks: int

    def row(self) -> dict:
        """One flat dict for a table."""
        out = {"section": self.index, "chainage_start": self.start,
               "chainage_end": self.end, "duration": self.duration,
               "blocks": self.blocks}
        for key in ("rms_filtered", "max_filtered", "n_mvz"):
            for point, value in getattr(self, key).items():
                out[f"{key}_{point}"] = value
        return out


class _Section:
    """Samples and blocks of a section still open."""

    __slots__ = ("filtered", "blocks", "samples", "first", "last")

    def __init__(self, points) -> None:
        self.filtered = {p: [] for p in points}
        self.blocks = {p: [] for p in points}
        self.samples = 0
        self.first = self.last = -1  # rated sample indices in it (-1: none)


class StreamedRide:
    """Ride metrics of carbody accelerations arriving in consecutive blocks.

    Parameters
    ----------
    sample_rate : float
        Sampling rate of the accelerations, at least 200 Hz [Hz].
    run_in : float
        Time dropped at the start, as :func:`~.evaluation.evaluate_ride`
        drops it [s].
    speed : float
        Running speed [m/s].
    section_length : float
        Length of a section, > 0 [m].
    chainage_at_start : float
        Chainage of the carbody centre at t = 0 [m] (the profile's start
        minus the distance from the leading wheelset to the centre).
    points : sequence of str
        Carbody points ("centre", "front", "rear").
    limits : dict, optional
        "rms" and "max" [m/s^2], default
        :data:`~.comfort.CARBODY_LIMITS`.
    on_section : callable, optional
        Called with each :class:`SectionRecord` as soon as it is complete.
    """

    def __init__(self, sample_rate: float, run_in: float, speed: float,
                 section_length: float, chainage_at_start: float = 0.0,
                 points=("centre", "front", "rear"), limits: dict | None = None,
                 on_section: Callable[[SectionRecord], None] | None = None) -> None:
        if not (math.isfinite(section_length) and section_length > 0):
            raise InputError(f"section_length={section_length!r} m; allowed: > 0 m")
        self.fs = float(sample_rate)
        self.start = int(round(run_in * self.fs))
        self.speed = float(speed)
        self.section_length = float(section_length)
        self.c0 = float(chainage_at_start)
        self.points = tuple(points)
        self.limits = dict(CARBODY_LIMITS if limits is None else limits)
        self.on_section = on_section
        sos = _band_pass_sos(self.fs, (0.4, 10.0))
        self.band = {p: SosStream(sos) for p in self.points}
        taps = WEIGHTINGS["Wb"].taps(self.fs)
        self.weight = {p: FilterStream(taps) for p in self.points}
        self.block = int(round(_BLOCK * self.fs))
        self.received = 0
        self.weighted_done = 0
        self.raw_sum = dict.fromkeys(self.points, 0.0)
        self.raw_squares = dict.fromkeys(self.points, 0.0)
        self.filtered_squares = dict.fromkeys(self.points, 0.0)
        self.extremes = {p: [np.inf, -np.inf] for p in self.points}
        self.block_rms = {p: [] for p in self.points}
        self.weighted_count = dict.fromkeys(self.points, 0)  # weighted outputs
        self.pending = {p: np.empty(0) for p in self.points}  # weighted, open block
        self.cc_tail = {p: np.empty(0) for p in self.points}  # weighted, last 5 s
        self.cc_offset = dict.fromkeys(self.points, 0)  # rated samples before it
        self.cc_time: list[float] = []
        self.cc = {p: [] for p in self.points}
        self.open: dict[int, _Section] = {}
        self.sections: list[SectionRecord] = []

    # -- positions ---------------------------------------------------------
    def _section_of(self, index):
        """Section number of sample indices (carbody centre chainage)."""
        chainage = self.c0 + self.speed * np.asarray(index) / self.fs
        return np.floor(chainage / self.section_length).astype(int)

    def _open(self, k: int) -> _Section:
        section = self.open.get(k)
        if section is None:
            section = self.open[k] = _Section(self.points)
        return section

    # -- input -------------------------------------------------------------
    def push(self, accelerations: dict) -> dict:
        """Take the next block of accelerations [m/s^2], one array per point.

        Returns
        -------
        dict
            The block's 0.4-10 Hz band-passed accelerations per point [m/s^2]
            (for the stored record the whole-line maxima are selected from).
        """
        sizes = {np.asarray(accelerations[p]).size for p in self.points}
        if len(sizes) != 1:
            raise InputError("every carbody point needs a block of the same length")
        n = sizes.pop()
        first = self.received
        index = np.arange(first, first + n)
        rated = index >= self.start
        filtered_out = {}
        for p in self.points:
            a = np.asarray(accelerations[p], dtype=float)
            self.raw_sum[p] += float(a[rated].sum())
            self.raw_squares[p] += float(np.dot(a[rated], a[rated]))
            filtered = self.band[p].push(a)
            filtered_out[p] = filtered
            kept = filtered[rated]
            self.filtered_squares[p] += float(np.dot(kept, kept))
            if kept.size:
                self.extremes[p][0] = min(self.extremes[p][0], float(kept.min()))
                self.extremes[p][1] = max(self.extremes[p][1], float(kept.max()))
            self._add_filtered(p, index[rated], kept)
            self._add_weighted(p, self.weight[p].push(a))
        self.received += n
        self._close_sections()
        return filtered_out

    def finish(self) -> None:
        """The record has ended: weight its last samples, close every section."""
        for p in self.points:
            self._add_weighted(p, self.weight[p].finish())
        self._close_sections(final=True)

    def _add_filtered(self, point, index, values) -> None:
        if not index.size:
            return
        sections = self._section_of(index)
        for k in np.unique(sections):
            section = self._open(int(k))
            inside = sections == k
            chosen = values[inside]
            section.filtered[point].append(chosen)
            if point == self.points[0]:
                section.samples += chosen.size
                taken = index[inside]
                if section.first < 0:
                    section.first = int(taken[0])
                section.last = int(taken[-1])

    def _add_weighted(self, point, weighted) -> None:
        """Weighted samples in order: 5-s blocks and Cc(t) once a second."""
        first = self.weighted_count[point]
        self.weighted_count[point] += weighted.size
        self.weighted_done = min(self.weighted_count.values())
        rated = weighted[max(self.start - first, 0):]
        if not rated.size:
            return
        # 5-s blocks from the end of the run-in, as mean_comfort_vertical cuts them
        data = np.concatenate([self.pending[point], rated])
        whole = data.size // self.block
        if whole:
            rms = np.sqrt(np.mean(data[:whole * self.block].reshape(whole, -1)**2,
                                  axis=1))
            done = len(self.block_rms[point])
            middles = self.start + (np.arange(done, done + whole) + 0.5) * self.block
            for value, k in zip(rms, self._section_of(middles), strict=True):
                self._open(int(k)).blocks[point].append(float(value))
            self.block_rms[point].extend(rms.tolist())
        self.pending[point] = data[whole * self.block:]
        self._continuous_comfort(point, rated)

    def _continuous_comfort(self, point, rated) -> None:
        """Cc(t): the rms over the preceding 5 s, every second after 5 s rated."""
        tail = np.concatenate([self.cc_tail[point], rated])
        offset = self.cc_offset[point]  # rated samples before tail[0]
        every = int(round(self.fs))
        cumulative = np.concatenate([[0.0], np.cumsum(tail**2)])
        known = offset + tail.size
        ends = np.arange(self.block + every * len(self.cc[point]), known + 1, every)
        local = ends - offset
        self.cc[point].extend(np.sqrt(
            (cumulative[local] - cumulative[local - self.block]) / self.block).tolist())
        if point == self.points[0]:
            self.cc_time.extend(((self.start + ends) / self.fs).tolist())
        keep = min(tail.size, self.block)
        self.cc_offset[point] = known - keep
        self.cc_tail[point] = tail[tail.size - keep:]

    def _close_sections(self, final: bool = False) -> None:
        """Report the sections the filtered and the weighted records have passed."""
        if final:
            ready = list(self.open)
        else:
            # a section is complete once both records are past its end
            passed = min(self.received, self.weighted_done - self.block)
            last = int(self._section_of(max(passed - 1, 0))) if passed > 0 else None
            ready = [k for k in self.open if last is not None and k < last]
        for k in sorted(ready):
            self._report(k, self.open.pop(k))

    def _report(self, k: int, section: _Section) -> None:
        if section.samples == 0 and not any(section.blocks.values()):
            return
        rms, maximum, n_mvz = {}, {}, {}
        for p in self.points:
            values = (np.concatenate(section.filtered[p]) if section.filtered[p]
                      else np.empty(0))
            rms[p] = float(np.sqrt(np.mean(values**2))) if values.size else math.nan
            if values.size:
                low, high = np.percentile(values, PERCENTILES)
                maximum[p] = float(max(abs(low), abs(high)))
            else:
                maximum[p] = math.nan
            blocks = section.blocks[p]
            n_mvz[p] = 6.0 * float(np.percentile(blocks, 95)) if blocks else math.nan
        start, end = k * self.section_length, (k + 1) * self.section_length
        if section.first >= 0:  # cut where the rated record starts or ends in it
            ds = self.speed / self.fs
            if section.first == self.start:  # no rated sample before it
                start = max(start, self.c0 + ds * section.first)
            end = min(end, self.c0 + ds * (section.last + 1))
        record = SectionRecord(k, start, end, section.samples / self.fs, rms,
                               maximum, n_mvz, len(section.blocks[self.points[0]]))
        self.sections.append(record)
        if self.on_section is not None:
            self.on_section(record)

    # -- results -----------------------------------------------------------
    @property
    def rated_samples(self) -> int:
        """Samples after the run-in [-]."""
        return max(self.received - self.start, 0)

    def totals(self, filtered_blocks: Callable[[str], Iterable[np.ndarray]]
               ) -> dict:
        """The metrics of this one record (see :func:`line_totals`)."""
        return line_totals([self], lambda piece, point: filtered_blocks(point))

    def continuous_comfort(self) -> tuple[np.ndarray, dict]:
        """(times [s], Cc_z per point [m/s^2]) every second after the first 5 s."""
        return np.array(self.cc_time), {p: np.array(v) for p, v in self.cc.items()}


def line_totals(rides, filtered_blocks) -> dict:
    """The metrics of one or more records (the pieces of a line) together.

    As :class:`~.evaluation.RideMetrics` names them: the rms of every rated
    sample, the 0.4-10 Hz rms and 0.15/99.85 % maximum over all of them,
    N_MVZ from every 5-s block of every piece.

    Parameters
    ----------
    rides : sequence of StreamedRide
        The finished records.
    filtered_blocks : callable
        ``filtered_blocks(piece, point)`` iterates over the stored
        band-passed record of that piece and point after its run-in, in
        blocks (it is read twice).

    Returns
    -------
    dict
        "rms", "rms_filtered", "max_filtered", "n_mvz", "comfort_class",
        "passes" (each per point) and "n_mvz_blocks", "duration" [s].

    Raises
    ------
    InputError
        If no piece has a 5-s block after its run-in.
    """
    rides = list(rides)
    first = rides[0]
    n = sum(r.rated_samples for r in rides)
    blocks = {p: [b for r in rides for b in r.block_rms[p]] for p in first.points}
    if n < 2 or not blocks[first.points[0]]:
        raise InputError(
            f"the line's rated record lasts {n / first.fs:.3g} s; ride metrics "
            f"need at least one {_BLOCK:g}-s block after the run-in")
    out = {k: {} for k in ("rms", "rms_filtered", "max_filtered", "n_mvz",
                           "comfort_class", "passes")}
    for p in first.points:
        mean = sum(r.raw_sum[p] for r in rides) / n
        squares = sum(r.raw_squares[p] for r in rides)
        out["rms"][p] = math.sqrt(max(squares / n - mean**2, 0.0))
        out["rms_filtered"][p] = math.sqrt(
            sum(r.filtered_squares[p] for r in rides) / n)
        extremes = (min(r.extremes[p][0] for r in rides),
                    max(r.extremes[p][1] for r in rides))

        def stored(p=p):
            for i in range(len(rides)):
                yield from filtered_blocks(i, p)

        low, high = exact_percentiles(stored, n, PERCENTILES, extremes)
        out["max_filtered"][p] = max(abs(low), abs(high))
        n_mvz = 6.0 * float(np.percentile(blocks[p], 95))
        out["n_mvz"][p] = n_mvz
        out["comfort_class"][p] = comfort_scale(n_mvz)
        out["passes"][p] = bool(out["max_filtered"][p] <= first.limits["max"]
                                and out["rms_filtered"][p] <= first.limits["rms"])
    out["n_mvz_blocks"] = len(blocks[first.points[0]])
    out["duration"] = sum((r.received - 1 - r.start) / r.fs for r in rides)
    return out


def exact_percentiles(blocks: Callable[[], Iterator[np.ndarray]], count: int,
                      percentiles, extremes) -> list[float]:
    """Percentiles of a record read in blocks, exactly as numpy.percentile gives them.

    Two passes: the first counts the values in 65 536 equal bins between the
    extremes, which locates the two order statistics each percentile
    interpolates between; the second keeps only the values in those bins
    and selects them. Memory is the bins and the few values kept.

    Parameters
    ----------
    blocks : callable
        ``blocks()`` returns an iterator over the record in blocks; called
        twice.
    count : int
        Number of values [-].
    percentiles : sequence of float
        In 0-100 [%].
    extremes : (float, float)
        Smallest and largest value.

    Returns
    -------
    list of float
        numpy's linear interpolation between order statistics.
    """
    low, high = float(extremes[0]), float(extremes[1])
    ranks = []
    for q in percentiles:
        h = (float(q) / 100.0) * (count - 1)  # numpy's virtual index
        below = int(math.floor(h))
        ranks.append((below, min(below + 1, count - 1), h - below))
    if high <= low:
        return [low] * len(ranks)
    bins = 1 << 16
    scale = bins / (high - low)

    def bin_of(x):
        return np.clip(((x - low) * scale).astype(np.int64), 0, bins - 1)

    counts = np.zeros(bins, dtype=np.int64)
    for block in blocks():
        counts += np.bincount(bin_of(block), minlength=bins)
    if int(counts.sum()) != count:
        raise InputError(f"the stored record holds {int(counts.sum())} values where "
                         f"{count} were written; it is incomplete or corrupt")
    starts = np.concatenate([[0], np.cumsum(counts)])  # rank of each bin's first
    wanted = sorted({r for below, above, _ in ranks for r in (below, above)})
    wanted_bins = {r: int(np.searchsorted(starts, r, side="right") - 1) for r in wanted}
    keep_bins = np.array(sorted(set(wanted_bins.values())))
    kept = {b: [] for b in keep_bins.tolist()}
    for block in blocks():
        b = bin_of(block)
        mask = np.isin(b, keep_bins)
        for value, k in zip(block[mask], b[mask], strict=True):
            kept[int(k)].append(float(value))
    ordered = {b: np.sort(v) for b, v in kept.items()}

    def value(rank):
        b = wanted_bins[rank]
        return float(ordered[b][rank - starts[b]])

    return [_lerp(value(below), value(above), fraction)
            for below, above, fraction in ranks]


def _lerp(a: float, b: float, t: float) -> float:
    """numpy.percentile's interpolation, in its order of operations."""
    return b - (b - a) * (1 - t) if t >= 0.5 else a + (b - a) * t
