"""Issue 13, check 2: ride metrics from streamed blocks equal the in-memory ones.

The independent values are railride's in-memory functions on the whole
record (:func:`mean_comfort_vertical`, :func:`carbody_statistics`,
:func:`continuous_comfort`, numpy.percentile); the streamed path continues
the same filters block by block, so they agree to round-off (1e-9 relative
stated; measured about 1e-13).
"""

import numpy as np
import pytest

from railride.vehicle.ride.comfort import (
    _band_pass_sos,
    band_pass,
    carbody_statistics,
    mean_comfort_vertical,
)
from railride.vehicle.ride.streaming import (
    FilterStream,
    SosStream,
    StreamedRide,
    exact_percentiles,
)
from railride.vehicle.ride.weighting import WEIGHTINGS

FS = 250.0


def _record(seconds, seed=0):
    """A carbody-like acceleration: filtered noise with a bending-mode tone."""
    rng = np.random.default_rng(seed)
    n = int(seconds * FS)
    t = np.arange(n) / FS
    noise = np.convolve(rng.standard_normal(n), np.ones(25) / 25, mode="same")
    return 0.3 * noise + 0.05 * np.sin(2 * np.pi * 8.7 * t) * (1 + np.sin(t / 7))


def _blocks(x, seed):
    rng = np.random.default_rng(seed)
    cuts = np.sort(rng.choice(np.arange(1, x.size), size=17, replace=False))
    return np.split(x, cuts)


@pytest.mark.parametrize("seed", [1, 2])
def test_weighting_in_blocks_equals_the_whole_record(seed):
    x = _record(120.0, seed)
    stream = FilterStream(WEIGHTINGS["Wb"].taps(FS))
    parts = [stream.push(b) for b in _blocks(x, seed)] + [stream.finish()]
    y = np.concatenate(parts)
    whole = WEIGHTINGS["Wb"].apply(x, FS)
    assert y.size == x.size
    np.testing.assert_allclose(y, whole, rtol=0, atol=1e-12 * np.abs(whole).max())


def test_band_pass_in_blocks_equals_the_whole_record():
    x = _record(60.0)
    stream = SosStream(_band_pass_sos(FS, (0.4, 10.0)))
    y = np.concatenate([stream.push(b) for b in _blocks(x, 3)])
    np.testing.assert_allclose(y, band_pass(x, FS), rtol=0, atol=1e-13)


@pytest.mark.parametrize("n", [2, 3, 1001, 20000])
def test_exact_percentiles_equal_numpy(n):
    rng = np.random.default_rng(n)
    x = np.round(rng.standard_t(3, n), 2)  # heavy tails and many ties
    parts = _blocks(x, n) if n > 20 else [x]
    got = exact_percentiles(lambda: iter(parts), n, (0.15, 50.0, 99.85),
                            (x.min(), x.max()))
    assert got == list(np.percentile(x, (0.15, 50.0, 99.85)))


def test_exact_percentiles_detect_a_short_record():
    x = np.arange(10.0)
    with pytest.raises(Exception, match="incomplete or corrupt"):
        exact_percentiles(lambda: iter([x[:9]]), 10, (50.0,), (0.0, 9.0))


def _streamed(records, run_in, speed=44.0, section=250.0, seed=4):
    ride = StreamedRide(FS, run_in, speed, section, chainage_at_start=-10.78,
                        points=tuple(records))
    stored = {p: [] for p in records}
    n = next(iter(records.values())).size
    cuts = np.sort(np.random.default_rng(seed).choice(np.arange(1, n), 11, False))
    for piece in np.split(np.arange(n), cuts):
        out = ride.push({p: a[piece] for p, a in records.items()})
        for p in records:
            stored[p].append(out[p])
    ride.finish()
    start = int(round(run_in * FS))
    filtered = {p: np.concatenate(v)[start:] for p, v in stored.items()}
    return ride, ride.totals(lambda p: iter(np.array_split(filtered[p], 7)))


def test_streamed_line_metrics_equal_the_in_memory_functions():
    records = {"centre": _record(200.0, 5), "front": _record(200.0, 6)}
    run_in = 5.0
    ride, totals = _streamed(records, run_in)
    start = int(run_in * FS)
    for p, a in records.items():
        comfort = mean_comfort_vertical(a, FS, discard=run_in)
        stats = carbody_statistics(a, FS, discard=run_in)
        assert totals["n_mvz"][p] == pytest.approx(comfort.n_mvz, rel=1e-9)
        assert totals["max_filtered"][p] == pytest.approx(stats.maximum, rel=1e-9)
        assert totals["rms_filtered"][p] == pytest.approx(stats.rms, rel=1e-9)
        assert totals["rms"][p] == pytest.approx(a[start:].std(), rel=1e-9)
        np.testing.assert_allclose(ride.block_rms[p], comfort.block_rms, rtol=1e-9)
        # Cc(t): the rms of the whole record's weighted signal over the 5 s
        # before each second, from 5 s after the run-in
        weighted = WEIGHTINGS["Wb"].apply(a, FS)[start:]
        ends = np.arange(int(5 * FS), weighted.size + 1, int(FS))
        cc = np.array([np.sqrt(np.mean(weighted[e - int(5 * FS):e] ** 2))
                       for e in ends])
        t = ends / FS
        got_t, got = ride.continuous_comfort()
        np.testing.assert_allclose(got[p], cc, rtol=1e-9)
        np.testing.assert_allclose(got_t, t + run_in, rtol=0, atol=1e-9)
    assert totals["n_mvz_blocks"] == comfort.block_rms.size


def test_sections_hold_their_own_samples_and_blocks():
    a = _record(100.0, 7)
    speed, length, run_in = 44.0, 250.0, 5.0
    ride, _ = _streamed({"centre": a}, run_in, speed, length)
    start = int(run_in * FS)
    filtered = band_pass(a, FS)
    chainage = -10.78 + speed * np.arange(a.size) / FS
    section = np.floor(chainage / length).astype(int)
    blocks = mean_comfort_vertical(a, FS, discard=run_in).block_rms
    middles = start + (np.arange(blocks.size) + 0.5) * 5 * FS
    block_section = np.floor((-10.78 + speed * middles / FS) / length).astype(int)
    assert [r.index for r in ride.sections] == sorted(set(section[start:]))
    for record in ride.sections:
        inside = (section == record.index) & (np.arange(a.size) >= start)
        values = filtered[inside]
        low, high = np.percentile(values, (0.15, 99.85))
        assert record.max_filtered["centre"] == pytest.approx(max(-low, high), rel=1e-9)
        assert record.rms_filtered["centre"] == pytest.approx(
            np.sqrt(np.mean(values**2)), rel=1e-9)
        assert record.duration == pytest.approx(inside.sum() / FS)
        mine = blocks[block_section == record.index]
        assert record.blocks == mine.size
        if mine.size:
            assert record.n_mvz["centre"] == pytest.approx(
                6 * np.percentile(mine, 95), rel=1e-9)
        # the covered stretch: the section's ends, cut where the rated record
        # starts (after the run-in) or ends inside it (a sample covers ds)
        ds = speed / FS
        covered = np.flatnonzero(inside)
        cut = chainage[covered[0]] if covered[0] == start else -np.inf
        assert record.start == pytest.approx(max(record.index * length, cut),
                                             abs=1e-9)
        assert record.end == pytest.approx(min((record.index + 1) * length,
                                               chainage[covered[-1]] + ds), abs=1e-9)
    first, *_, last = ride.sections
    assert first.start == pytest.approx(-10.78 + speed * run_in)  # the run-in's end
    assert last.end == pytest.approx(min((last.index + 1) * length,  # the record's
                                         -10.78 + speed * a.size / FS))
