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

__all__ = ["Helper", "allowed", "split", "forks", "in_helper"]

_state = {"allowed": False, "helper": False, "parent": 0, "conn": None}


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


def forks() -> bool:
    """Whether a :class:`Helper` entered here and now would fork."""
    return _state["allowed"] and not _state["helper"]


def in_helper() -> bool:
    """Whether this process is a helper (or a helper's fork)."""
    return _state["helper"]


_NOTE = "in railride's helper process:\n"


def _transportable(error: BaseException) -> BaseException:
    """``error`` as it can cross a pipe, with its traceback where it helps."""
    if not isinstance(error, RailrideError) and not any(
            note.startswith(_NOTE) for note in getattr(error, "__notes__", ())):
        error.add_note(_NOTE + "".join(traceback.format_exception(error)).rstrip())
    try:
        pickle.loads(pickle.dumps(error))
        return error
    except Exception:  # an exception that cannot be pickled
        return RuntimeError("".join(traceback.format_exception(error)).rstrip())


def _reply(conn: Connection, status: str, value) -> None:
    """Send (status, value) to the caller; a value that cannot go, as an error."""
    try:
        conn.send((status, value))
    except OSError:  # the caller is gone: nobody to tell
        pass
    except Exception as error:  # it cannot be pickled (nothing was written)
        with contextlib.suppress(OSError):
            conn.send(("error", RuntimeError(
                f"railride's helper process could not send back {type(value)}: "
                f"{error}")))


def _caller_gone() -> bool:
    """Whether the process that forked this one has ended (it was re-parented)."""
    return _state["helper"] and os.getppid() != _state["parent"]


def _fork(child: Callable[[Connection], None],
          group: bool = False) -> tuple[int, Connection]:
    """Fork a process that runs ``child(its end of a pipe)`` and exits.

    The child never returns into the caller's code, whatever it raises; it
    ignores Ctrl-C and dies of SIGTERM (the stops are blocked across the
    fork, so none lands in the caller's handlers between the fork and that),
    holds no pipe to anyone but its parent, and does its linear algebra on
    one thread (:func:`_one_thread`). With ``group``, it leads a process
    group of its own, set on both sides of the fork so that it is in place
    whichever runs first.

    Returns
    -------
    tuple
        (the child's pid, this end of the pipe).
    """
    from multiprocessing.connection import Pipe

    for stream in (sys.stdout, sys.stderr):  # nothing buffered is written twice
        with contextlib.suppress(Exception):
            stream.flush()
    mine, theirs = Pipe()
    mask = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
    try:
        pid = os.fork()
    except BaseException:
        signal.pthread_sigmask(signal.SIG_SETMASK, mask)
        mine.close()
        theirs.close()
        raise
    if pid == 0:
        code = 1
        try:
            signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C is the caller's
            signal.signal(signal.SIGTERM, signal.SIG_DFL)  # a TERM ends it at once
            signal.signal(signal.SIGALRM, signal.SIG_DFL)
            signal.pthread_sigmask(signal.SIG_SETMASK, mask - _STOPS)
            if group:
                with contextlib.suppress(OSError):
                    os.setpgid(0, 0)
            mine.close()
            if _state["conn"] is not None:  # a helper's pipe to its caller
                _state["conn"].close()
            _state.update(helper=True, parent=os.getppid(), conn=theirs)
            _one_thread()
            child(theirs)
            code = 0
        finally:
            os._exit(code)
    signal.pthread_sigmask(signal.SIG_SETMASK, mask)
    if group:
        with contextlib.suppress(OSError):  # the child may have set it already
            os.setpgid(pid, pid)
    theirs.close()
    return pid, mine


#: The signals by which the command stops (SIGALRM: a stop raised again,
#: :func:`railride.interrupts.lost`), those the system has.
_STOPS = {getattr(signal, name) for name in ("SIGINT", "SIGTERM", "SIGALRM")
          if hasattr(signal, name)}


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


def _end(pid: int, group: bool) -> str:
    """Kill a forked process (its whole group with ``group``); how it ended."""
    with contextlib.suppress(ProcessLookupError, PermissionError):
        if group:
            os.killpg(pid, signal.SIGKILL)
    with contextlib.suppress(ProcessLookupError, PermissionError):
        os.kill(pid, signal.SIGKILL)
    try:
        code = os.waitstatus_to_exitcode(os.waitpid(pid, 0)[1])
    except ChildProcessError:
        return "reaped already"
    return f"killed by signal {-code}" if code < 0 else f"exit code {code}"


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
    *args
        Its arguments (they are in the helper's memory by the fork).
    """

    def __init__(self, prepare: Callable, *args) -> None:
        self.prepare, self.args = prepare, args
        self.pid, self._conn = 0, None

    def __enter__(self) -> Helper:
        if forks():  # a stop waits until the helper is known, so that it is ended
            held = signal.pthread_sigmask(signal.SIG_BLOCK, _STOPS)
            try:
                self.pid, self._conn = _fork(self._serve, group=True)
            finally:
                try:  # a stop that came meanwhile is raised here
                    signal.pthread_sigmask(signal.SIG_SETMASK, held)
                except BaseException:
                    self.close()
                    raise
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
        except BaseException as error:  # raised when the job comes
            prepared, failure = None, error
        try:
            message = conn.recv()
        except (EOFError, OSError):  # the caller is gone
            return
        if message is None:
            return
        try:
            if failure is not None:
                raise failure
            job, payload = message
            _reply(conn, "ok", job(prepared, payload))
        except BaseException as error:
            _reply(conn, "error", _transportable(error))

    def finish(self, job: Callable, payload):
        """Run ``job(prepared, payload)`` in the helper; return its result.

        ``job`` and ``payload`` are pickled to the helper (module-level
        functions, plain data); a payload that cannot be, or a helper that
        has died, is reported on stderr in one line and the job is done in
        this process instead.

        Raises
        ------
        Exception
            What the job raised (the helper's traceback added as a note for
            an error that is not railride's).
        """
        if not self.forked:
            return job(self.prepare(*self.args), payload)
        try:
            try:
                self._conn.send((job, payload))
            except OSError:  # the helper died before the job was sent
                raise EOFError from None
            except Exception as error:  # cannot be pickled: nothing was sent
                self.close()
                print(f"railride: the run could not be handed to the helper process "
                      f"({error}); finishing in this process", file=sys.stderr)
                return job(self.prepare(*self.args), payload)
            status, value = self._conn.recv()
        except (EOFError, OSError):  # the helper died
            ended = self.close()
            print(f"railride: the helper process ended unexpectedly ({ended}); "
                  "finishing in this process", file=sys.stderr)
            return job(self.prepare(*self.args), payload)
        except BaseException:  # Ctrl-C while waiting: end it before anything else
            self.close()
            raise
        self.close()
        if status == "error":
            raise value
        return value

    def close(self) -> str:
        """End the helper and its fork (if still running); how it ended."""
        if not self.forked:
            return ""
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
        have stopped. A fork that dies has its tasks done again here; a
        helper whose caller has ended stops between two tasks.
    """
    if not (_state["helper"] and len(tasks) > 1):
        return [task() for _, task in tasks]
    theirs, mine, loads = [], [], [0.0, 0.0]
    for index in sorted(range(len(tasks)), key=lambda i: -tasks[i][0]):
        side = 0 if loads[0] <= loads[1] else 1
        (mine if side == 0 else theirs).append(index)
        loads[side] += tasks[index][0]
    outcome = {}

    def run(indices, caught=Exception) -> None:
        for index in indices:
            if _caller_gone():  # nobody will read what it writes
                os._exit(0)
            try:
                outcome[index] = ("ok", tasks[index][1]())
            except caught as error:
                outcome[index] = ("error", error)
                return

    def fork_side(conn: Connection) -> None:
        run(theirs, BaseException)
        _reply(conn, "ok", {i: (status, _transportable(value) if status == "error"
                                else value) for i, (status, value) in outcome.items()})

    pid, conn = _fork(fork_side)
    try:
        run(mine)
        try:
            status, value = conn.recv()
        except (EOFError, OSError):  # the fork died: its tasks again, here
            run(theirs)
        else:
            if status == "error":  # its results could not be sent back
                raise value
            outcome.update(value)
    finally:
        conn.close()
        _end(pid, group=False)
    for index in range(len(tasks)):
        status, value = outcome.get(index, ("ok", None))
        if status == "error":
            raise value
    return [outcome[index][1] for index in range(len(tasks))]
