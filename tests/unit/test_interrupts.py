"""railride's stops by signal (Ctrl-C, SIGTERM): what survives CPython's corners."""

import os
import signal
import subprocess
import sys
import textwrap

import pytest

from railride import interrupts

posix = pytest.mark.skipif(not hasattr(signal, "SIGTERM") or os.name != "posix",
                           reason="POSIX signals")


@posix
@pytest.mark.parametrize(("raised", "status"), [("KeyboardInterrupt", -2),
                                                 ("interrupts.Stop", 143)])
def test_a_stop_inside_exec_code_does_not_kill_the_process(tmp_path, raised, status):
    # CPython 3.11 marks a plain KeyboardInterrupt that leaves code run by
    # exec of a string (as a dataclass's methods are made at import) as
    # unhandled, and `python -m railride` then dies of SIGINT whatever it
    # returns; the first case shows the mark, the second that railride's
    # Stop escapes it.
    script = textwrap.dedent(f"""
        import os, signal, sys
        from railride import interrupts

        def handler(signum, frame):
            raise {raised}

        signal.signal(signal.SIGTERM, handler)
        try:
            exec("import os, signal, time\\n"
                 "os.kill(os.getpid(), signal.SIGTERM)\\n"
                 "time.sleep(5)")
        except KeyboardInterrupt:
            pass
        sys.exit(143)
    """)
    (tmp_path / "stop_in_exec.py").write_text(script)
    done = subprocess.run([sys.executable, "-m", "stop_in_exec"], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60)
    if raised == "KeyboardInterrupt" and done.returncode == 143:
        pytest.skip("this Python does not mark the KeyboardInterrupt")
    assert done.returncode == status, done.stderr


def test_a_stop_that_was_lost_is_raised_again_by_the_next_solve(monkeypatch):
    # A stop raised where Python ignores exceptions (a weakref callback in
    # an import) is lost; the command then stops as its next solve starts.
    monkeypatch.setattr(interrupts._state, "leaving", False)
    with pytest.raises(interrupts.Stop):
        interrupts.leave()
    assert type(interrupts.Stop()) is not KeyboardInterrupt
    assert isinstance(interrupts.Stop(), KeyboardInterrupt)
    with pytest.raises(interrupts.Stop), interrupts.solving():
        pytest.fail("the solve started")
    monkeypatch.setattr(interrupts._state, "leaving", False)
    with interrupts.solving():  # a library caller's state: it runs
        pass


def test_a_second_sigterm_does_not_cut_the_clean_up_short(monkeypatch):
    # The first SIGTERM raises Stop; a second one while the command cleans
    # up (ends its helper, removes its staging folder) is counted, not raised.
    for name, value in (("leaving", False), ("terminated", False), ("count", 0)):
        monkeypatch.setattr(interrupts._state, name, value)
    with pytest.raises(interrupts.Stop):
        interrupts.terminate(signal.SIGTERM, None)
    interrupts.terminate(signal.SIGTERM, None)  # returns
    assert interrupts.terminated()


@posix
def test_a_stop_python_could_not_raise_is_raised_again(monkeypatch):
    # Python ignores an exception raised in a weakref callback or __del__;
    # the command's unraisable hook raises a Stop again from ordinary code.
    import time
    from types import SimpleNamespace

    others = []
    monkeypatch.setattr(sys, "__unraisablehook__", others.append)
    previous = signal.getsignal(signal.SIGALRM)
    try:
        interrupts.lost(SimpleNamespace(exc_value=ValueError("not a stop")))
        assert len(others) == 1
        with pytest.raises(interrupts.Stop):
            interrupts.lost(SimpleNamespace(exc_value=interrupts.Stop()))
            time.sleep(2)
    finally:
        signal.setitimer(signal.ITIMER_REAL, 0)
        signal.signal(signal.SIGALRM, previous)


def test_each_command_starts_without_an_earlier_stop(monkeypatch, capsys):
    # A stop earlier in the process (a notebook's Ctrl-C) must not turn a
    # real ImportError of a later command into "interrupted".
    from railride.scenarios import cli

    def fails(args):
        raise ImportError("a real import failure")

    monkeypatch.setattr(cli, "_cmd_list", fails)
    monkeypatch.setattr(interrupts._state, "count", 1)
    monkeypatch.setattr(interrupts._state, "terminated", True)
    monkeypatch.setattr(interrupts._state, "leaving", False)
    with pytest.raises(ImportError, match="a real import failure"):
        cli.main(["list"])

    def stopped_inside_an_import(args):  # as a SIGTERM there leaves the state
        interrupts._state.terminated = interrupts._state.leaving = True
        raise ImportError("initialization failed")

    monkeypatch.setattr(cli, "_cmd_list", stopped_inside_an_import)
    assert cli.main(["list"]) == 143
    assert capsys.readouterr().err == "railride: terminated (SIGTERM)\n"
