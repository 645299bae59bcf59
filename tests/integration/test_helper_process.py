"""``railride run`` with its helper process: the same files, and clean stops.

The command line rates a ride and writes its files in a helper process
forked before the solve (railride.scenarios.run.background); ``--in-process``
does it all in one process after the solve, as railride did before. These
run the real command (a subprocess), as a user does.
"""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = [pytest.mark.exudyn,
              pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")]


def _command(path, results, *options):
    return [sys.executable, "-m", "railride", "run", str(path), "--results",
            str(results), *options]


def _processes_running(marker: str) -> list[int]:
    """Processes whose command line names ``marker`` (a forked helper's does)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if marker in (entry / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(entry.name))
            except OSError:  # gone meanwhile
                pass
    return found


def _none_left(marker: str) -> bool:
    deadline = time.monotonic() + 10
    while _processes_running(marker) and time.monotonic() < deadline:
        time.sleep(0.1)
    return not _processes_running(marker)


#: A carbody from a modes file (a coach that holds tabulated shapes) and the
#: default one.
MODES_FILE = Path(__file__).parents[2] / "scenarios" / "data" / \
    "carbody_modes_example.csv"


@pytest.mark.parametrize("extra", [
    "", f'[vehicle]\ncarbody_modes_file = "{MODES_FILE}"\n[run]\n'],
    ids=["beam", "modes-file"])
def test_the_helper_writes_what_one_process_writes(small_scenario, tmp_path, extra):
    path = small_scenario(distance="600 m")
    if extra:  # the [run] table stays last: its keys follow; 2 ms follows the
        # file's 70 Hz mode (4 ms is warned of: under 4 steps a period)
        text = path.read_text().replace("[run]\n", extra)
        path.write_text(text.replace('time_step = "4 ms"', 'time_step = "2 ms"'))
    for run, options in (("helper", ()), ("one", ("--in-process",))):
        done = subprocess.run(_command(path, tmp_path / "res", "--run", run,
                                       "--quiet", *options), capture_output=True,
                              text=True)
        assert done.returncode == 0 and not done.stderr, done.stderr
    a, b = (tmp_path / "res" / "t" / run for run in ("helper", "one"))
    names = sorted(str(p.relative_to(a)) for p in a.rglob("*") if p.is_file())
    assert names == sorted(str(p.relative_to(b)) for p in b.rglob("*") if p.is_file())
    assert {"accelerations.png", "psd.png", "hysteresis.png", "comfort.png",
            "modal.png", "timeseries.csv", "psd.csv"} <= set(names)
    for name in names:
        if name in ("metrics.json", "report.md"):
            continue
        assert (a / name).read_bytes() == (b / name).read_bytes(), name
    metrics = [json.loads((f / "metrics.json").read_text()) for f in (a, b)]
    for m in metrics:
        assert 0 < m["simulation_time"] <= m["wall_time"]
        for key in ("simulation_time", "wall_time"):
            m.pop(key)
        m["point"].pop("wall_time")
    assert metrics[0] == metrics[1]
    reports = [[line for line in (f / "report.md").read_text().splitlines()
                if "simulation wall time" not in line] for f in (a, b)]
    assert reports[0] == reports[1]


@pytest.mark.parametrize(("stop", "status", "last"), [
    ("ctrl-c", 130, "railride: interrupted"),
    ("sigterm", 143, "railride: terminated (SIGTERM)")])
@pytest.mark.parametrize("when", ["solving", "writing"])
def test_ctrl_c_stops_the_command_and_its_helper(small_scenario, tmp_path, when,
                                                 stop, status, last):
    path = small_scenario(distance="4 km", name=f"stop_{when}")
    process = subprocess.Popen(_command(path, tmp_path / "res"),
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                               text=True, start_new_session=True)
    deadline, line = time.monotonic() + 120, ""
    while "simulating" not in line and time.monotonic() < deadline:
        line = process.stderr.readline()
    if when == "writing":  # the first figure is in the staging folder
        staged = tmp_path / "res" / f"stop_{when}"
        while not list(staged.glob(".*.partial/*.png")) and time.monotonic() < deadline:
            time.sleep(0.01)
    if stop == "ctrl-c":
        os.killpg(process.pid, signal.SIGINT)  # as a terminal's Ctrl-C does
    else:  # as `kill` does: the command only (Python's default: die at once)
        process.send_signal(signal.SIGTERM)
    out, err = process.communicate(timeout=60)
    assert process.returncode == status, err
    assert err.strip().splitlines()[-1] == last
    assert "Traceback" not in err
    assert _none_left(str(path))  # the helper and its fork ended with it
    # and nothing came back after the staging folder was removed
    folder = tmp_path / "res" / f"stop_{when}"
    assert not folder.exists() or not any(folder.iterdir()), list(folder.iterdir())



@pytest.mark.parametrize(("stop", "status"), [("SIGTERM", 143), ("SIGINT", 130)])
def test_a_stop_during_the_helpers_fork_ends_the_helper(small_scenario, tmp_path, stop,
                                                        status):
    # The signal arrives while the fork has it blocked (here sent right after
    # os.fork returns in the caller): it is raised once the helper is known,
    # and the helper is ended with the command, not left running.
    path = small_scenario(distance="4 km", name="fork_window")
    script = tmp_path / "stop_at_fork.py"
    script.write_text(f"""
import os, signal, sys
real = os.fork

def fork():
    os.fork = real
    pid = real()
    if pid:
        os.kill(os.getpid(), signal.{stop})
    return pid

os.fork = fork
sys.argv = ["railride", "run", {str(path)!r}, "--results", {str(tmp_path / "res")!r}]
from railride.scenarios.cli import main
sys.exit(main())
""")
    with (tmp_path / "err.txt").open("w") as err:  # a file: a helper left over
        done = subprocess.run([sys.executable, str(script)],  # would hold a pipe
                              stdout=subprocess.DEVNULL, stderr=err, timeout=120)
    stderr = (tmp_path / "err.txt").read_text()
    assert done.returncode == status, stderr
    assert "Traceback" not in stderr
    # ended and reaped before the command returned (it used to run on for
    # seconds, until it found its caller gone)
    assert not _processes_running(str(script))
