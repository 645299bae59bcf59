"""Work beside the solve: a helper process forked before it.

Done in one process, ``railride run scenarios/ride_quality.toml`` spent more
time after its simulation than in it (measured: a 1.3 s solve, then 0.8 s
importing scipy.signal and matplotlib, 0.3 s for the frequency-domain
estimate, 0.5 s writing the time-series CSV and 1.9 s drawing five figures).
Most of that does not need the response, or needs only the response:

- :class:`Helper` forks a process before the solve. While the solve runs on
  one core, the helper runs ``prepare`` on the other (the imports, the
  frequency-domain estimate); after the solve it is sent the response and
  finishes the job (the rating, the files);
- :func:`split` runs a job's independent tasks (the files, the figures) in
  the helper and in a second process forked from it, which has everything
  imported and the run in memory already.

The helper computes what the calling process would: the same functions, the
same files byte for byte (tested). Only the command line asks for it
(:func:`allowed`): a library caller's process (a notebook kernel, with its
threads) is never forked, and where ``os.fork`` does not exist the job runs
in the calling process, after the solve, as before.

Faults: an exception in the helper is raised in the caller (with the
helper's traceback as a note when it is not one of railride's errors); a
helper that dies (killed, out of memory) is reported on stderr and its job
is done again in the calling process. A helper runs in a process group of
its own, so the terminal's Ctrl-C reaches only the caller; the caller ends
the group (the helper and its fork) whenever it leaves early, before its
staging folder is removed.
"""

from __future__ import annotations

import contextlib
import os
import pickle
import signal
import sys
import traceback
from collections.abc import Callable, Sequence
from typing import TYPE_CHECKING

from ...errors import RailrideError

if TYPE_CHECKING:
    from multiprocessing.connection import Connection

__all__ = ["Helper", "allowed", "split", "in_helper"]

_state = {"allowed": False, "helper": False}


@contextlib.contextmanager
def allowed(allow: bool = True):
    """Within this block, :class:`Helper` may fork (where ``os.fork`` exists).

    The ``railride`` command enters it when it is the process's command
    (not a ``main([...])`` called from Python); ``railride run
    --in-process`` enters ``allowed(False)``.
    """
    before = _state["allowed"]
    _state["allowed"] = allow and hasattr(os, "fork")
    try:
        yield
    finally:
        _state["allowed"] = before


def in_helper() -> bool:
    """Whether this process is a helper (or a helper's fork)."""
    return _state["helper"]


def _transportable(error: BaseException) -> BaseException:
    """``error`` as it can cross a pipe, with its traceback where it helps."""
    if not isinstance(error, RailrideError):  # a bug: keep where it happened
        error.add_note("in railride's helper process:\n" + "".join(
            traceback.format_exception(error)).rstrip())
    try:
        pickle.loads(pickle.dumps(error))
        return error
    except Exception:  # an exception that cannot be pickled
        return RuntimeError("".join(traceback.format_exception(error)).rstrip())


def _exit_quietly(conn: Connection, message) -> None:
    try:
        conn.send(message)
    except Exception:  # the caller is gone: nobody to tell
        pass
    finally:
        os._exit(0)


def _fork(group: bool = False) -> tuple[int, Connection]:
    """Fork; in the child, start as a helper. Returns (pid, this end).

    With ``group``, the child leads a process group of its own (set on both
    sides of the fork, so that it is in place whichever runs first).
    """
    from multiprocessing.connection import Pipe

    for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
        with contextlib.suppress(Exception):
            stream.flush()
    mine, theirs = Pipe()
    pid = os.fork()
    if group:
        with contextlib.suppress(OSError):  # the child may have set it already
            os.setpgid(pid if pid else 0, 0)
    if pid == 0:
        mine.close()
        _state["helper"] = True
        signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's
        _one_thread()
        return 0, theirs
    theirs.close()
    return pid, mine


def _one_thread() -> None:
    """Linear algebra on one thread: a helper shares the machine with the solve.

    Measured on the main job: the frequency-domain estimate on OpenBLAS's
    two threads ran no faster than on one and slowed the solve beside it
    by a fifth. The libraries loaded already (numpy's) are limited with
    threadpoolctl, those loaded later by their environment variables.
    """
    from threadpoolctl import threadpool_limits

    for name in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ[name] = "1"
    threadpool_limits(1)


def _end(pid: int, group: bool) -> int:
    """Kill a forked process (its whole group with ``group``); its exit status."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if group:
            os.killpg(pid, signal.SIGKILL)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(ChildProcessError):
        return os.waitpid(pid, 0)[1]
    return 0


class Helper:
    """A forked process that prepares a job while the caller computes.

    Use it as a context manager: on entering, ``prepare(*args)`` starts in
    the helper; :meth:`finish` then sends the helper the rest of the job and
    returns its result. Leaving the block ends the helper, whatever state it
    is in. Without :func:`allowed` (or ``os.fork``), nothing is forked and
    :meth:`finish` runs ``prepare`` and the job in this process.

    Parameters
    ----------
    prepare : callable
        Run at once in the helper; its result is the job's first argument.
        Module-level, as everything sent to the helper must be picklable.
    *args
        Its arguments (they are in the helper's memory by the fork).
    """

    def __init__(self, prepare: Callable, *args) -> None:
        self.prepare, self.args = prepare, args
        self.pid, self._conn = 0, None

    def __enter__(self) -> Helper:
        if _state["allowed"] and not _state["helper"]:
            pid, conn = _fork(group=True)
            if pid == 0:
                try:
                    self._serve(conn)
                finally:
                    os._exit(1)  # never back into the caller's code
            self.pid, self._conn = pid, conn
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    @property
    def forked(self) -> bool:
        """The job runs in a helper process (not in this one)."""
        return self.pid != 0

    def _serve(self, conn: Connection) -> None:
        try:
            prepared, failure = self.prepare(*self.args), None
        except BaseException as error:
            prepared, failure = None, error
        try:
            message = conn.recv()
            if message is None:
                os._exit(0)
            if failure is not None:
                raise failure
            job, payload = message
            reply = ("ok", job(prepared, payload))
        except BaseException as error:
            reply = ("error", _transportable(error))
        _exit_quietly(conn, reply)

    def finish(self, job: Callable, payload):
        """Run ``job(prepared, payload)`` in the helper; return its result.

        Raises
        ------
        Exception
            What the job raised (the helper's traceback added as a note for
            an error that is not railride's).
        """
        if not self.forked:
            return job(self.prepare(*self.args), payload)
        try:
            self._conn.send((job, payload))
            status, value = self._conn.recv()
        except (EOFError, OSError):  # the helper died
            code = self.close()
            print(f"railride: the helper process ended unexpectedly (status {code}); "
                  "finishing in this process", file=sys.stderr)
            return job(self.prepare(*self.args), payload)
        except BaseException:  # Ctrl-C while waiting: end it before anything else
            self.close()
            raise
        self.close()
        if status == "error":
            raise value
        return value

    def close(self) -> int:
        """End the helper and its forks (if still running); its exit status."""
        if not self.forked:
            return 0
        pid, self.pid = self.pid, 0
        self._conn.close()
        return _end(pid, group=True)


def split(tasks: Sequence[tuple[float, Callable[[], object]]]) -> list:
    """Run independent tasks; in a helper, shared with a fork of it.

    Parameters
    ----------
    tasks : sequence of (weight, callable)
        Each callable takes no argument; ``weight`` is its expected cost
        (any unit), by which the tasks are dealt to the two processes.

    Returns
    -------
    list
        The tasks' results, in the order of ``tasks``.

    Raises
    ------
    Exception
        The first failure (in the order of ``tasks``), after both processes
        have stopped.
    """
    if not (_state["helper"] and len(tasks) > 1):
        return [task() for _, task in tasks]
    theirs, mine, loads = [], [], [0.0, 0.0]
    for index in sorted(range(len(tasks)), key=lambda i: -tasks[i][0]):
        side = 0 if loads[0] <= loads[1] else 1
        (mine if side == 0 else theirs).append(index)
        loads[side] += tasks[index][0]
    pid, conn = _fork()
    if pid == 0:
        outcome = {}
        for index in theirs:
            try:
                outcome[index] = ("ok", tasks[index][1]())
            except BaseException as error:
                outcome[index] = ("error", _transportable(error))
                break
        _exit_quietly(conn, outcome)
    outcome = {}
    try:
        for index in mine:
            try:
                outcome[index] = ("ok", tasks[index][1]())
            except Exception as error:
                outcome[index] = ("error", error)
                break
        try:
            outcome.update(conn.recv())
        except (EOFError, OSError):  # the fork died: its tasks again, here
            for index in theirs:
                outcome[index] = ("ok", tasks[index][1]())
    finally:
        conn.close()
        _end(pid, group=False)
    for index in range(len(tasks)):
        status, value = outcome.get(index, ("ok", None))
        if status == "error":
            raise value
    return [outcome[index][1] for index in range(len(tasks))]
