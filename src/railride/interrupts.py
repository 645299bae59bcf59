"""Ctrl-C that stops cleanly, even inside the Exudyn solver.

A KeyboardInterrupt raised inside an Exudyn user function surfaces as a
solver failure, so a plain Ctrl-C during a run looked like a failed run (and
in a sweep was recorded as a failed point). Instead, while railride solves,
SIGINT only sets a flag; the post-step hook sees it and stops the solver at
the end of the step, and the run then raises KeyboardInterrupt: an
interrupted run is never a failed one.

A sweep asks for a gentler first Ctrl-C (:func:`graceful`): the running
points finish, no new one starts; a second Ctrl-C stops at once. What a
stopped sweep does to keep its finished points (record them, terminate its
workers, write its table) runs :func:`shielded`: a further Ctrl-C is
counted there but cannot cut it short.

Handlers are installed only in the main thread of a process whose SIGINT
is not ignored (sweep worker processes ignore it: Ctrl-C is their parent's
job). This module imports nothing of railride.
"""

from __future__ import annotations

import signal
import sys
import threading
from contextlib import contextmanager

__all__ = ["solving", "graceful", "shielded", "stop_now", "stop_requested",
           "pressed", "terminate", "terminated", "leave", "leaving", "lost", "fresh",
           "Stop"]


class Stop(KeyboardInterrupt):
    """A stop asked by a signal (Ctrl-C, SIGTERM), raised by railride's handlers.

    Caught wherever KeyboardInterrupt is. A subclass, because CPython 3.11
    marks a plain KeyboardInterrupt that leaves code run by ``exec`` of a
    string (a dataclass's methods, made as a module is imported) as
    unhandled, and the process then dies of SIGINT whatever status it
    returns (seen with a stop 0.2-0.5 s after the start of a run); the mark
    is set for that exact type only.
    """


class _State:
    count = 0  # SIGINTs since the outermost context was entered
    depth = 0  # nested contexts that installed the handler
    solving = 0  # solver calls in progress
    shielded = 0  # clean-up sections in progress
    graceful = False
    previous = None
    terminated = False  # SIGTERM arrived (:func:`terminate`)
    leaving = False  # the command is stopping (:func:`leave`)


_state = _State()


def _handler(signum, frame):
    _state.count += 1
    if _state.shielded:
        return  # clean-up after a stop: it finishes, then the stop goes on
    if _state.graceful and _state.count == 1:
        sys.stderr.write("railride: stopping after the running point(s); Ctrl-C "
                         "again to stop at once\n")
        return
    if _state.solving:
        return  # the post-step hook stops the solver at the end of this step
    raise Stop


def _can_install() -> bool:
    return (threading.current_thread() is threading.main_thread()
            and signal.getsignal(signal.SIGINT) is not signal.SIG_IGN)


@contextmanager
def _installed():
    if _state.depth == 0:
        if not _can_install():
            yield False
            return
        _state.previous = signal.signal(signal.SIGINT, _handler)
        _state.count = 0
    _state.depth += 1
    try:
        yield True
    finally:
        _state.depth -= 1
        if _state.depth == 0:
            signal.signal(signal.SIGINT, _state.previous)
            _state.graceful = False


@contextmanager
def graceful():
    """A sweep's loop: the first Ctrl-C asks to stop after the running point.

    Check :func:`stop_requested` between points.
    """
    with _installed() as active:
        if active:
            _state.graceful = True
        yield


@contextmanager
def shielded():
    """Clean-up after a stop: a Ctrl-C inside is counted but raises nothing.

    Only where railride's handler is installed (inside :func:`graceful` or
    :func:`solving`); elsewhere it changes nothing.
    """
    _state.shielded += 1
    try:
        yield
    finally:
        _state.shielded -= 1


@contextmanager
def solving():
    """Around a solver call: Ctrl-C stops the solver at the end of a step.

    Raises
    ------
    KeyboardInterrupt
        On leaving, if Ctrl-C asked the solver to stop.
    """
    with _installed():
        if _state.leaving:  # a stop that was lost (see :func:`leave`)
            raise Stop
        before = _state.count
        _state.solving += 1
        try:
            yield
        finally:
            _state.solving -= 1
        if stop_now() and _state.count > before:
            raise Stop


def terminate(signum, frame):
    """SIGTERM's handler in the ``railride`` command: stop at once, cleanly.

    A batch system's time limit, ``kill`` or a container's stop sends
    SIGTERM; Python's default ends the process on the spot, with a run's
    staging folder left behind. Here it counts as Ctrl-C pressed twice: a
    solve stops at the end of its step, a sweep records its finished points
    and terminates its workers, and every clean-up runs.
    """
    _state.terminated = True
    _state.count = max(_state.count, 1) + 1
    if _state.leaving or _state.shielded or _state.solving:
        _state.leaving = True  # stopping already: its clean-up is not cut short;
        return  # a solve stops at the end of its step
    leave()


def leave():
    """Raise :class:`Stop` for the ``railride`` command: it is leaving.

    Recorded first: a stop raised where Python ignores exceptions (a
    weakref callback: seen once in 40 SIGTERMs 0.15-0.4 s after the start
    of a ride, twice in 26 stops of a line survey) is lost; :func:`lost`
    raises it again from ordinary code, and the next solve raises it as it
    starts (:func:`solving`).
    """
    _state.leaving = True
    raise Stop


def lost(unraisable) -> None:
    """``sys.unraisablehook`` of the ``railride`` command.

    A :class:`Stop` that Python could not raise (it landed in a weakref
    callback or a ``__del__``) is raised again 5 ms later, from a SIGALRM
    handler, and so from ordinary code, without the traceback Python
    prints for it; anything else goes to Python's own hook.
    """
    if not isinstance(unraisable.exc_value, Stop) or not hasattr(signal, "setitimer"):
        sys.__unraisablehook__(unraisable)
        return
    signal.signal(signal.SIGALRM, _again)
    signal.setitimer(signal.ITIMER_REAL, 0.005)


def _again(signum, frame):
    if _state.shielded or _state.solving:
        return  # the solve or clean-up already knows (``leaving``)
    raise Stop


def fresh() -> None:
    """A new command in this process (``railride.main`` called again): no stop."""
    if _state.depth == 0:
        _state.count = 0
        _state.terminated = _state.leaving = False


def terminated() -> bool:
    """SIGTERM has stopped this process (:func:`terminate`)."""
    return _state.terminated


def leaving() -> bool:
    """The command is stopping (:func:`leave`; SIGTERM, or the command's Ctrl-C)."""
    return _state.leaving


def stop_requested() -> bool:
    """Ctrl-C was pressed (in a sweep: finish the running points, start none)."""
    return _state.depth > 0 and _state.count > 0


def stop_now() -> bool:
    """Ctrl-C asks the running solver to stop at the end of the step."""
    return _state.depth > 0 and _state.count > (1 if _state.graceful else 0)


def pressed() -> int:
    """Ctrl-C presses counted since railride's handler was last installed.

    Kept after the outermost context is left: the command line reads it to
    know that what ran was stopped by Ctrl-C and is on its way out.
    """
    return _state.count
