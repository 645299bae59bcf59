"""The helper process beside a solve: where its work runs, and its faults."""

import os
import signal
import time

import pytest

from railride.errors import InputError
from railride.scenarios.run import background
from railride.scenarios.run.background import Helper, split

pytestmark = pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")


def _pid_and(value):
    return os.getpid(), value


def _job(prepared, payload):
    return {"prepared": prepared, "payload": payload, "pid": os.getpid()}


def _failing_job(prepared, payload):
    raise payload


def _sleep(seconds):
    time.sleep(seconds)
    return os.getpid()


def _blas_threads():
    import numpy  # noqa: F401  (its OpenBLAS)
    from threadpoolctl import threadpool_info

    return {info["num_threads"] for info in threadpool_info()}


def test_without_allowed_everything_runs_here():
    with Helper(_pid_and, "x") as helper:
        assert not helper.forked
        result = helper.finish(_job, 3)
    assert result == {"prepared": (os.getpid(), "x"), "payload": 3, "pid": os.getpid()}


def test_allowed_runs_prepare_and_job_in_one_other_process():
    with background.allowed(), Helper(_pid_and, "x") as helper:
        assert helper.forked
        result = helper.finish(_job, [1, 2])
    helper_pid, value = result["prepared"]
    assert helper_pid != os.getpid() and result["pid"] == helper_pid
    assert value == "x" and result["payload"] == [1, 2]
    with pytest.raises(ChildProcessError):  # reaped: no zombie left
        os.waitpid(helper_pid, os.WNOHANG)


def test_allowed_false_and_nesting_restore():
    with background.allowed():
        with background.allowed(False), Helper(_pid_and, 1) as helper:
            assert not helper.forked
        with Helper(_pid_and, 1) as helper:
            assert helper.forked
            helper.finish(_job, None)
    with Helper(_pid_and, 1) as helper:
        assert not helper.forked


def test_the_helpers_linear_algebra_is_on_one_thread():
    with background.allowed(), Helper(_blas_threads) as helper:
        assert helper.finish(_job, None)["prepared"] == {1}


def test_a_railride_error_in_the_job_is_raised_here_as_it_was():
    with background.allowed(), Helper(_pid_and, 1) as helper:
        with pytest.raises(InputError, match="bad value; allowed: a good one"):
            helper.finish(_failing_job, InputError("bad value; allowed: a good one"))


def test_a_bug_in_the_job_keeps_the_helpers_traceback():
    with background.allowed(), Helper(_pid_and, 1) as helper:
        with pytest.raises(ZeroDivisionError) as caught:
            helper.finish(_failing_job, ZeroDivisionError("x"))
    note = "\n".join(caught.value.__notes__)
    assert "in railride's helper process" in note and "_failing_job" in note


def test_a_failing_prepare_is_raised_at_finish():
    with background.allowed(), Helper(int, "not a number") as helper:
        with pytest.raises(ValueError, match="invalid literal"):
            helper.finish(_job, None)


def test_a_helper_that_dies_is_replaced_by_this_process(capsys):
    with background.allowed(), Helper(_sleep, 0.0) as helper:
        os.kill(helper.pid, signal.SIGKILL)
        result = helper.finish(_job, "p")
    assert result["pid"] == os.getpid() and result["prepared"] == os.getpid()
    assert "helper process ended unexpectedly" in capsys.readouterr().err


def test_leaving_early_ends_the_helper_at_once():
    start = time.perf_counter()
    with pytest.raises(RuntimeError, match="the solve failed"):
        with background.allowed(), Helper(_sleep, 60.0) as helper:
            pid = helper.pid
            raise RuntimeError("the solve failed")
    assert time.perf_counter() - start < 30
    with pytest.raises(ProcessLookupError):
        os.kill(pid, 0)


def _split_job(prepared, payload):
    weights = payload
    return split([(w, os.getpid) for w in weights]), os.getpid()


def test_split_shares_the_tasks_with_a_fork_in_order():
    with background.allowed(), Helper(_pid_and, 1) as helper:
        pids, helper_pid = helper.finish(_split_job, [4.0, 1.0, 1.0, 1.0, 1.0])
    assert len(pids) == 5 and os.getpid() not in pids
    # the heaviest task in the helper, the next four in the fork
    assert pids[0] == helper_pid and len(set(pids[1:])) == 1 and pids[1] != helper_pid


def test_split_outside_a_helper_runs_in_order_here():
    calls = []
    assert split([(1.0, lambda: calls.append("a") or 1),
                  (5.0, lambda: calls.append("b") or 2)]) == [1, 2]
    assert calls == ["a", "b"]


def _split_failing(prepared, payload):
    def fail():
        raise InputError("task two failed")

    return split([(2.0, os.getpid), (1.0, fail), (1.0, os.getpid)])


def test_split_raises_a_tasks_error_after_both_stopped():
    with background.allowed(), Helper(_pid_and, 1) as helper:
        with pytest.raises(InputError, match="task two failed"):
            helper.finish(_split_failing, None)


def _split_fork_dies(prepared, payload):
    helper_pid = os.getpid()

    def die_in_the_fork():
        if os.getpid() != helper_pid:
            os._exit(3)
        return "done here"

    return split([(2.0, lambda: "first"), (1.0, die_in_the_fork)])


def test_split_redoes_the_tasks_of_a_fork_that_died():
    with background.allowed(), Helper(_pid_and, 1) as helper:
        assert helper.finish(_split_fork_dies, None) == ["first", "done here"]


def test_a_payload_that_cannot_be_pickled_is_finished_here(capsys):
    with background.allowed(), Helper(_pid_and, 1) as helper:
        result = helper.finish(_job, lambda: None)  # a lambda does not pickle
    assert result["pid"] == os.getpid()
    assert "could not be handed to the helper process" in capsys.readouterr().err


def _fail_in(which):
    """_one_thread that fails in the helper ('helper') or in its fork ('fork')."""
    caller = os.getpid()

    def one_thread():
        in_helper = os.getppid() == caller
        if (which == "helper") == in_helper:
            raise RuntimeError(f"set-up failed in the {which}")

    return one_thread


def test_a_helper_whose_set_up_fails_never_runs_the_callers_code(monkeypatch, capsys):
    monkeypatch.setattr(background, "_one_thread", _fail_in("helper"))
    with background.allowed(), Helper(_pid_and, 1) as helper:
        result = helper.finish(_job, "p")
    # had the child returned into this test, it would have finished it twice
    assert result["pid"] == os.getpid()
    assert "ended unexpectedly (exit code 1)" in capsys.readouterr().err


def test_a_split_fork_whose_set_up_fails_has_its_tasks_done_in_the_helper(
        monkeypatch):
    monkeypatch.setattr(background, "_one_thread", _fail_in("fork"))
    with background.allowed(), Helper(_pid_and, 1) as helper:
        pids, helper_pid = helper.finish(_split_job, [2.0, 1.0, 1.0])
    assert pids == [helper_pid] * 3


def _split_bug(prepared, payload):
    def fail():
        raise KeyError("in the fork")

    return split([(2.0, os.getpid), (1.0, fail)])  # the light one goes to the fork


def test_a_bugs_note_is_added_once_across_the_fork():
    with background.allowed(), Helper(_pid_and, 1) as helper:
        with pytest.raises(KeyError, match="in the fork") as caught:
            helper.finish(_split_bug, None)
    notes = caught.value.__notes__
    assert len(notes) == 1 and "in railride's helper process" in notes[0]


def _tasks_after_the_caller_died(prepared, payload):
    log, count = payload

    def task(k):
        def write():
            time.sleep(0.2)
            with open(log, "a") as handle:
                handle.write(f"{k}\n")
        return write

    return split([(1.0, task(k)) for k in range(count)])


def test_a_helper_stops_between_tasks_once_its_caller_has_ended(tmp_path):
    log = tmp_path / "tasks.log"
    code = f"""
import os, sys
sys.path.insert(0, {str(os.path.dirname(__file__))!r})
from railride.scenarios.run import background
from test_background import _pid_and, _tasks_after_the_caller_died
with background.allowed():
    helper = background.Helper(_pid_and, 1).__enter__()
    helper._conn.send((_tasks_after_the_caller_died, ({str(log)!r}, 20)))
    print(helper.pid, flush=True)
    import time; time.sleep(0.5)
    os._exit(0)  # the caller ends without a word to its helper
"""
    import subprocess
    import sys

    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=60)
    helper_pid = int(done.stdout.split()[0])
    deadline = time.monotonic() + 10
    while time.monotonic() < deadline:
        try:
            os.kill(helper_pid, 0)
        except ProcessLookupError:
            break
        time.sleep(0.05)
    else:
        pytest.fail("the helper outlived its caller by 10 s")
    time.sleep(0.5)  # its fork stops after its own task
    written = log.read_text().split()
    assert 0 < len(written) < 20
    time.sleep(0.5)
    assert log.read_text().split() == written  # nothing writes any more


def test_a_rides_memory_estimate_counts_the_helper_where_it_forks(small_scenario):
    from railride.scenarios.config.loader import load_scenario
    from railride.scenarios.run import resources
    from railride.scenarios.run.validation import validate

    scenario = load_scenario(small_scenario(distance="600 m"))
    alone = resources.estimate_run(13.5, 4e-3, 4e-3, True, 0).memory
    beside = resources.estimate_run(13.5, 4e-3, 4e-3, True, 0, helper=True).memory
    assert beside - alone == pytest.approx(100 * 2**20 + 360 * 13.5 / 4e-3)
    limit = alone + (beside - alone) // 2  # the profile's samples add well below
    validate(scenario, max_memory=limit)
    with background.allowed(), pytest.raises(InputError, match="of memory, above"):
        validate(scenario, max_memory=limit)
