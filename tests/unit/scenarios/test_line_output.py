"""The outputs of a line run: the chainage figure, the repairs table, the report.

Built from a survey made directly (no simulation): 300 km of 500 m sections
with Cc(t) every second, optionally split by a gap of 60 km, and a measured
geometry's repairs by the thousand. The figure is inspected through its
artists (``save_figure`` is wrapped to keep the figure).
"""

import csv
import json
import math

import numpy as np
import pytest

import railride
from railride.scenarios.output import figures as figure_module
from railride.scenarios.output import line as output
from railride.scenarios.run.line import LineNote, LineSurvey
from railride.vehicle.track.measured import EVENT_ACTIONS, EVENT_KINDS, GeometryEvent

POINTS = ("centre", "front", "rear")
SPEED = 160 / 3.6  # [m/s]

SCENARIO = """
[scenario]
name = "line"
kind = "line"
description = "a survey made up for the outputs"
[secondary]
variants = ["nonlinear"]
[track]
spectra = ["ore-b176-low"]
[run]
speeds = ["160 km/h"]
distance = "300 km"
[line]
section_length = "500 m"
hot_spots = 10
"""


def _survey(length=300e3, gap=None, hot_spots=10, events=()):
    """A survey of ``length`` m in 500 m sections; ``gap`` (a, b) [m] left out."""
    rng = np.random.default_rng(1)
    pieces = [(0.0, length)] if gap is None else [(0.0, gap[0]), (gap[1], length)]
    rows = []
    for index, (a, b) in enumerate(pieces):
        for start in np.arange(a, b, 500.0):
            level = 1.0 + 0.5 * math.sin(start / 7e3) + 0.1 * rng.random()
            rows.append({
                "piece": index, "section": len(rows), "chainage_start": float(start),
                "chainage_end": float(start + 500.0), "duration": 500.0 / SPEED,
                "blocks": 2, "quality_d1": 1e-3 * level,
                **{f"rms_filtered_{p}": 0.2 * level * (1 + k) for k, p in
                   enumerate(POINTS)},
                **{f"max_filtered_{p}": 0.8 * level * (1 + k) for k, p in
                   enumerate(POINTS)},
                **{f"n_mvz_{p}": level * (1 + 0.3 * k) for k, p in enumerate(POINTS)}})
    chainage = np.concatenate([np.arange(a + 250.0, b - 250.0, SPEED)
                               for a, b in pieces])
    wave = 0.1 + 0.05 * np.sin(chainage / 7e3) + 0.02 * rng.random(chainage.size)
    comfort = {"time": chainage / SPEED, "chainage": chainage,
               **{p: wave * (1 + 0.5 * k) for k, p in enumerate(POINTS)}}
    worst = sorted(rows, key=lambda r: -r["max_filtered_rear"] - 1e-3 * r["section"])
    totals = {"rms": dict.fromkeys(POINTS, 0.2), "rms_filtered": dict.fromkeys(
        POINTS, 0.2), "max_filtered": dict.fromkeys(POINTS, 1.0),
        "n_mvz": dict.fromkeys(POINTS, 1.0),
        "comfort_class": dict.fromkeys(POINTS, "comfortable"),
        "passes": dict.fromkeys(POINTS, True), "n_mvz_blocks": 100,
        "duration": chainage.size}
    return LineSurvey(rows, totals, worst[:hot_spots], comfort, list(events), pieces,
                      SPEED, "nonlinear", {"rms": 0.75, "max": 2.5})


@pytest.fixture
def drawn(monkeypatch, tmp_path):
    """Draw a survey's chainage figure into tmp_path; return the figure."""
    kept = []
    save = figure_module.save_figure

    def keep(fig, path, margins=None):
        kept.append(fig)
        return save(fig, path, margins)

    monkeypatch.setattr(figure_module, "save_figure", keep)

    def draw(survey):
        assert output.chainage_figure(tmp_path / "chainage.png", survey) == \
            "chainage.png"
        assert (tmp_path / "chainage.png").stat().st_size > 10_000
        return kept[-1]

    return draw


def _line(ax, gid):
    (found,) = [line for line in ax.get_lines() if line.get_gid() == gid]
    return found


def _ranks(ax) -> list[int]:
    texts = [t.get_text() for t in ax.texts if t.get_gid() == "hot_spot_label"]
    return sorted(int(r) for text in texts for r in text.replace("\n", ",").split(","))


def test_every_hot_spot_is_marked_and_numbered_as_in_the_table(drawn):
    survey = _survey()
    ax = drawn(survey).axes[0]
    assert _ranks(ax) == list(range(1, len(survey.hot_spots) + 1))
    markers = _line(ax, "hot_spot_markers")
    centres = [0.5 * (s["chainage_start"] + s["chainage_end"]) / 1e3
               for s in survey.hot_spots]
    np.testing.assert_allclose(markers.get_xdata(), centres)
    assert markers.get_marker() == "v" and not markers.get_clip_on()


def test_hot_spots_beyond_the_numbered_are_marked_unnumbered(drawn):
    survey = _survey(hot_spots=35)
    ax = drawn(survey).axes[0]
    assert _ranks(ax) == list(range(1, output.HOT_SPOTS_LABELLED + 1))
    assert len(_line(ax, "hot_spot_markers").get_xdata()) == 35


def test_close_hot_spots_share_a_label_and_far_ones_do_not():
    # two sections side by side at 300 km are 1.7 pt apart: one label
    labels = output.hot_spot_labels([100.25, 100.75, 200.0], span=300.0, width=680.0)
    assert [text for _, text in labels] == ["1,2", "3"]
    assert labels[0][0] == pytest.approx(100.5)
    # at 20 km they stand 17 pt apart: a label each
    labels = output.hot_spot_labels([10.25, 10.75], span=20.0, width=680.0)
    assert [text for _, text in labels] == ["1", "2"]
    # a cluster of twenty: every rank once, four to a line
    labels = output.hot_spot_labels(100 + 0.5 * np.arange(20), 300.0, 680.0)
    assert len(labels) == 1 and labels[0][1].count("\n") == 4


def test_the_legends_stand_beside_the_panels_not_on_them(drawn):
    fig = drawn(_survey())
    renderer = fig.canvas.get_renderer()
    legends = [ax.get_legend() for ax in fig.axes if ax.get_legend() is not None]
    assert len(legends) == 2  # the points and limit; Cc's aggregation
    right = max(ax.get_window_extent(renderer).x1 for ax in fig.axes)
    for legend in legends:
        box = legend.get_window_extent(renderer)
        assert box.x0 >= right and box.x1 <= fig.bbox.x1


def test_cc_of_a_long_line_is_aggregated_and_keeps_its_peaks(drawn):
    survey = _survey()
    assert survey.comfort["chainage"].size > 6000
    ax = drawn(survey).axes[3]
    for p in POINTS:
        line = _line(ax, f"cc_{p}")
        assert len(line.get_xdata()) <= output.CC_BINS + 1
    band = ax.collections[-1].get_paths()[0].vertices[:, 1]
    assert band.max() == pytest.approx(survey.comfort["rear"].max())
    assert band.min() == pytest.approx(survey.comfort["rear"].min())
    # a short line: every value, no band
    width = output.cc_bin_width(np.arange(0.0, 20e3, SPEED))
    assert width == 0.0


def test_cc_aggregate_bins_by_chainage_and_breaks_at_a_jump():
    chainage = np.concatenate([np.arange(0.0, 10e3, 40.0), np.arange(20e3, 30e3, 40.0)])
    values = np.sin(chainage)
    x, mean, low, high = output.cc_aggregate(chainage, values, 1000.0)
    (gap,) = np.flatnonzero(np.isnan(x))
    assert gap == 10 and x.size == 21  # ten bins a stretch, a NaN between
    assert np.all(x[:gap] < 10.0) and np.all(x[gap + 1:] > 20.0)
    block = values[:25]  # the first 1000 m
    assert mean[0] == pytest.approx(block.mean())
    assert (low[0], high[0]) == (block.min(), block.max())
    # width 0: every value kept, the NaN still between the stretches
    x, mean, _, _ = output.cc_aggregate(chainage, values, 0.0)
    assert x.size == chainage.size + 1 and np.isnan(mean[250])


def test_a_gap_is_a_gap_in_every_panel_and_the_style_holds(drawn):
    survey = _survey(gap=(100e3, 160e3))
    fig = drawn(survey)
    lines = [line for ax in fig.axes for line in ax.get_lines()
             if (line.get_gid() or "").startswith(("sections_", "cc_"))]
    assert len(lines) == 3 * 3 + 3 + 1  # three panels of points, Cc, D1
    for line in lines:
        x = np.asarray(line.get_xdata(), dtype=float)
        assert np.isnan(x).sum() == 1, line.get_gid()  # one break, at the gap
        finite = x[np.isfinite(x)]
        assert not np.any((finite > 100.0) & (finite < 160.0))
        # no segment drawn across the gap: the NaN stands between its sides
        at = np.flatnonzero(np.isnan(x))[0]
        assert x[at - 1] <= 100.0 and x[at + 1] >= 160.0
        assert line.get_linestyle() == "-" and line.get_marker() in ("None", None)
    # contiguous, the same lines without a break
    for line in drawn(_survey()).axes[0].get_lines():
        if (line.get_gid() or "").startswith("sections_"):
            assert not np.isnan(np.asarray(line.get_xdata(), dtype=float)).any()


def test_section_steps_are_two_points_a_section_broken_at_a_new_piece():
    rows = [{"piece": 0, "chainage_start": 0.0, "chainage_end": 500.0},
            {"piece": 0, "chainage_start": 500.0, "chainage_end": 1000.0},
            {"piece": 1, "chainage_start": 1000.0, "chainage_end": 1500.0},
            {"piece": 1, "chainage_start": 2000.0, "chainage_end": 2500.0}]
    x, y = output.section_steps(rows, [1.0, 2.0, 3.0, 4.0])
    np.testing.assert_array_equal(x, [0, 0.5, 0.5, 1, np.nan, 1, 1.5, np.nan, 2, 2.5])
    np.testing.assert_array_equal(y, [1, 1, 2, 2, np.nan, 3, 3, np.nan, 4, 4])


SHORT = LineNote("short piece", 25000.0, 300.0, "not run",
                 "piece at 25000.0 m (300.0 m) is shorter than the 420 m a rated "
                 "run needs; not run")


def _all_events():
    return [GeometryEvent(kind, 12345.25 + k, 7.5, 40 + k, action)
            for k, (kind, action) in enumerate(
                (kind, action) for kind in EVENT_KINDS for action in EVENT_ACTIONS)]


def test_every_repair_is_a_row_of_its_fields():
    events = [*_all_events(), SHORT]
    for event, row in zip(events, output.repair_rows(events), strict=True):
        assert row == {"chainage [m]": event.chainage, "length [m]": event.length,
                       "file line [-]": event.line, "kind": event.kind,
                       "action": event.action, "description": event.describe()}
    assert output.repair_rows([SHORT])[0]["file line [-]"] == ""


def _write(tmp_path, survey, csv_file=False):
    scenario_file = tmp_path / "line.toml"
    scenario_file.write_text(SCENARIO)
    scenario = railride.load_scenario(scenario_file)
    out = tmp_path / "run"
    out.mkdir()
    (out / "timeseries.h5").write_bytes(b"stand-in")
    if csv_file:
        (out / "timeseries.csv").write_text("time [s]\n0\n")
    output.write_line(out, scenario, survey)
    return out


def test_thousands_of_repairs_are_counted_listed_in_part_and_tabled_whole(tmp_path):
    repeated = [GeometryEvent("repeated", 12000.0 + 2.5 * k, 0.0, 3 + 11 * k,
                              "averaged") for k in range(3201)]
    split = GeometryEvent("gap", 20000.0, 5000.25, 40000, "split")
    events = [*repeated[:1000], split, *repeated[1000:], SHORT]
    said = [e.describe() for e in events]
    out = _write(tmp_path, _survey(length=30e3, events=events))

    with (out / output.REPAIRS_FILE).open(newline="") as handle:
        table = list(csv.DictReader(handle))
    assert len(table) == len(events)
    assert [r["description"] for r in table] == said
    assert list(table[0]) == list(output.REPAIR_COLUMNS)
    assert table[1000] == {"chainage [m]": "20000.0", "length [m]": "5000.25",
                           "file line [-]": "40000", "kind": "gap",
                           "action": "split", "description": split.describe()}
    assert float(table[3201]["chainage [m]"]) == 12000.0 + 2.5 * 3200

    report = (out / "report.md").read_text()
    bullets = [line for line in report.splitlines() if line.startswith("- ")
               and not line.startswith(("- line:", "- speed:", "- rated:",
                                        "- wall time"))]
    assert bullets == [f"- {e}" for e in said[:output.EVENTS_LISTED]]
    assert "| repeated | averaged | 3201 |" in report
    assert "| gap | split | 1 |" in report
    assert "| short piece | not run | 1 |" in report
    assert f"The first {output.EVENTS_LISTED} of {len(events)}" in report
    assert f"`{output.REPAIRS_FILE}`" in report
    assert len(report) < 10_000

    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["events"] == said[:output.EVENTS_LISTED]
    assert metrics["events_total"] == len(events)
    assert metrics["events_by_kind"] == {"repeated averaged": 3201, "gap split": 1,
                                         "short piece not run": 1}
    assert metrics["events_file"] == output.REPAIRS_FILE
    assert output.REPAIRS_FILE in metrics["files"]


def test_a_line_without_repairs_writes_no_repairs_table(tmp_path):
    out = _write(tmp_path, _survey(length=30e3))
    assert not (out / output.REPAIRS_FILE).exists()
    report = (out / "report.md").read_text()
    assert "geometry as measured" not in report
    assert output.REPAIRS_FILE not in report
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["events"] == [] and metrics["events_total"] == 0
    assert metrics["events_file"] is None


def test_a_few_repairs_are_all_listed(tmp_path):
    events = _all_events()[:3]
    report = (_write(tmp_path, _survey(length=30e3, events=events))
              / "report.md").read_text()
    assert "## The geometry as measured" in report
    assert all(f"- {e.describe()}" in report for e in events)
    assert "All 3, in the order found" in report


@pytest.mark.parametrize("csv_file", [False, True])
def test_the_report_names_every_file_written(tmp_path, csv_file):
    out = _write(tmp_path, _survey(length=30e3), csv_file=csv_file)
    report = (out / "report.md").read_text()
    for name in ("timeseries.h5", "sections.csv", "hot_spots.csv", "comfort.csv",
                 "chainage.png", "metrics.json"):
        assert f"`{name}`" in report
    assert ("`timeseries.csv`" in report) is csv_file
    metrics = json.loads((out / "metrics.json").read_text())
    assert ("timeseries.csv" in metrics["files"]) is csv_file


def test_hot_spots_carry_their_rank_in_table_report_and_metrics(tmp_path):
    survey = _survey(length=30e3)
    out = _write(tmp_path, survey)
    with (out / "hot_spots.csv").open(newline="") as handle:
        table = list(csv.DictReader(handle))
    assert [int(r["rank [-]"]) for r in table] == list(range(1, 11))
    assert [float(r["chainage_start [m]"]) for r in table] == [
        s["chainage_start"] for s in survey.hot_spots]
    metrics = json.loads((out / "metrics.json").read_text())
    assert [s["rank"] for s in metrics["hot_spots"]] == list(range(1, 11))
    report = (out / "report.md").read_text()
    first = survey.hot_spots[0]
    assert (f"| 1 | {first['chainage_start'] / 1e3:.3f}-"
            f"{first['chainage_end'] / 1e3:.3f} |") in report
