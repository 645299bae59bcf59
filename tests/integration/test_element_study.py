"""The shipped element scenario end to end: figures, table, report."""

import csv
import json

import pytest

import railride
from railride.scenarios.cli import main

pytestmark = pytest.mark.exudyn


def test_dumitriu2016_element_scenario_writes_everything(tmp_path, capsys):
    code = main(["run", "dumitriu2016_element", "--results",
                 str(tmp_path), "--run", "r1", "--quiet"])
    assert code == 0
    out = tmp_path / "dumitriu2016_element" / "r1"
    for fig in (12, 13, 14, 15, 16, 17):
        (png,) = out.glob(f"fig{fig}_*.png")
        assert png.stat().st_size > 10_000
    metrics = json.loads((out / "metrics.json").read_text())
    assert metrics["all_match_paper"] is True
    # Both time-domain rigs within 0.5 % of the closed form on every number.
    assert metrics["rig_max_deviation_percent"] < 0.5
    assert metrics["exudyn_max_deviation_percent"] < 0.5
    with (out / "section5_comparison.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    assert len(rows) == 29
    assert "| S | 10 | 1 | kN/mm | 0.63 |" in (out / "report.md").read_text()
    for name in ("scenario.toml", "resolved.json", "versions.json"):
        assert (out / name).exists()
    assert not list(tmp_path.glob("dumitriu2016_element/.*"))  # no staging left
    # A second run under the same name is refused; nothing is overwritten.
    code = main(["run", "dumitriu2016_element", "--results",
                 str(tmp_path), "--run", "r1", "--quiet"])
    assert code == 2
    assert "exists already" in capsys.readouterr().err


def test_an_element_without_friction_is_studied(tmp_path):
    # F_fmax = 0 (allowed: >= 0) zeroes the friction rows of the closed form;
    # their rig-vs-closed-form percentage was a ZeroDivisionError, nothing
    # written. Where both are 0 the difference is 0; the other rows still
    # agree within the rigs' 0.5 %.
    path = tmp_path / "e.toml"
    path.write_text('[scenario]\nname = "e"\nkind = "element-study"\n'
                    '[element]\nparameter_set = "dumitriu2016"\nf_f_max = "0 N"\n'
                    '[study]\nmethods = ["rig"]\n')
    assert main(["run", str(path), "--results", str(tmp_path), "--run", "r",
                 "--quiet"]) == 0
    with (tmp_path / "e" / "r" / "section5_comparison.csv").open() as handle:
        rows = list(csv.DictReader(handle))
    friction = [r for r in rows if float(r["closed-form"]) == 0]
    assert friction and all(float(r["rig"]) == 0 for r in friction)
    assert all(abs(float(r["rig_vs_closed_form_percent"])) < 0.5 for r in rows)
    study = railride.load_scenario(path).run(results=None)  # in a notebook: a line
    assert repr(study) == (f"ElementStudy({len(rows)} Section 5 numbers, closed-form, "
                           f"rig; {len(study.loops)} loop(s))")
