"""What a run will take, estimated before it starts, and the limits it must fit.

Measured on ``railride run`` of the ride kind (peak resident memory and
output against distance at 1-16 km, 2 and 4 ms steps, 250 Hz outputs): about
180 MB to start, then 1.7 kB of memory and 0.5 kB of time-series CSV per
output sample, with the integration step adding little (the committed
records and the outputs are kept per output sample). The track profile
costs about 230-280 B per sample to synthesise and hold (its spline, the
ramp, a defect added), and a measured file 270-340 B per line to parse
(the parser keeps a Python tuple per line before the arrays: 8-13 times
the file's size); a run holds its profile beside its records. The estimate
rounds these up; it is a guard against a distance, step, profile spacing
or file that would exhaust the machine, not a forecast.

The same module bounds what else a scenario can make grow without limit:
an element study's rig points and a sweep's worker processes.
"""

from __future__ import annotations

import os
import shutil
from dataclasses import dataclass
from pathlib import Path

from ...errors import InputError

__all__ = ["ResourceEstimate", "estimate_run", "estimate_line", "check_resources",
           "profile_memory", "check_profile_memory", "estimate_element_study",
           "max_workers", "check_workers", "DEFAULT_MAX_MEMORY", "WORKERS_PER_CPU"]

#: Memory a run may be estimated to need before it is refused [bytes]; the
#: command line's ``--max-memory`` (in GiB) raises it.
DEFAULT_MAX_MEMORY = 8 * 2**30

_BASE = 256 * 2**20  # interpreter, numpy, scipy, Exudyn, matplotlib
_PER_SAMPLE = 2048  # bytes of memory per output sample
_PER_STEP = 256  # bytes per integration step (rail input, records)
#: Bytes per step the wheelsets' and the track's sensors and the wheel loads
#: at every step add on a flexible track (measured, 200 s at 0.25 ms written
#: every 4 ms: 856 MB on the lumped track against 559 MB on the rigid one).
_PER_STEP_FLEXIBLE = 384
_OUTPUT_PER_SAMPLE = 600  # bytes of time series per output sample
_PER_PROFILE_SAMPLE = 400  # bytes per track profile sample (or profile file line)
_PER_RIG_STEP = 64  # bytes a kept rig result holds per step of its cycle
_RIG_WORK_PER_STEP = 512  # bytes of one rig run's working arrays per step

#: Most worker processes a sweep starts per CPU of the machine: each holds
#: its own interpreter, Exudyn and model (about 256 MB), so more only add
#: memory, not speed.
WORKERS_PER_CPU = 4


@dataclass(frozen=True)
class ResourceEstimate:
    """Estimated memory and output of one run.

    Attributes
    ----------
    memory : int
        Peak resident memory [bytes].
    output : int
        Files written [bytes] (0 for a sweep point, which keeps no series).
    """

    memory: int
    output: int


#: What the command line's helper process beside a ride's solve adds
#: (:mod:`.background`): its own imports, and the response it is sent
#: (measured, proportional set size of both processes: +123 MB at 8 km and
#: +167 MB at 30 km of the main job, 45 000 and 169 000 output samples).
_HELPER_BASE = 100 * 2**20
_HELPER_PER_SAMPLE = 360


def estimate_run(duration: float, time_step: float, output_step: float,
                 writes_series: bool = True,
                 profile_samples: float = 0, helper: bool = False,
                 flexible: bool = False) -> ResourceEstimate:
    """Estimate a coach run's memory and output.

    Parameters
    ----------
    duration : float
        Simulated time [s].
    time_step, output_step : float
        Integration step and output interval [s].
    writes_series : bool
        The run writes its time series (ride and comparison kinds).
    profile_samples : float
        Samples of the track profile the run makes (a measured file: its
        lines) [-].
    helper : bool
        A helper process rates the run and writes its files beside it.
    flexible : bool
        The wheelsets run on a flexible track (more sensors, wheel loads).
    """
    samples = duration / output_step
    steps = duration / time_step
    per_step = _PER_STEP + (_PER_STEP_FLEXIBLE if flexible else 0)
    memory = (_BASE + _PER_SAMPLE * samples + per_step * steps
              + _PER_PROFILE_SAMPLE * profile_samples
              + (_HELPER_BASE + _HELPER_PER_SAMPLE * samples if helper else 0))
    return ResourceEstimate(int(memory),
                            int(_OUTPUT_PER_SAMPLE * samples if writes_series else 0))


#: Bytes of ``timeseries.h5`` per output sample of a line run (about 40
#: columns of float64, gzip-compressed with shuffle to about two thirds).
_STORED_PER_SAMPLE = 240


def estimate_line(duration: float, segment: float, time_step: float,
                  output_step: float, profile_samples: float,
                  csv: bool = False) -> ResourceEstimate:
    """Estimate a line run's memory and output.

    Memory is a run's for one segment of ``segment`` seconds (the line is
    solved, stored and rated segment by segment) plus its profile; the
    output is the HDF5 store of every sample (and the CSV if asked for).

    Parameters
    ----------
    duration : float
        Simulated time of the whole line [s].
    segment : float
        Simulated time of a segment [s].
    time_step, output_step : float
        Integration step and output interval [s].
    profile_samples : float
        Samples of the line's profile [-].
    csv : bool
        The time series are also written as CSV.
    """
    one = estimate_run(min(segment, duration), time_step, output_step, False,
                       profile_samples)
    samples = duration / output_step
    per_sample = _STORED_PER_SAMPLE + (_OUTPUT_PER_SAMPLE if csv else 0)
    return ResourceEstimate(one.memory, int(per_sample * samples))


def profile_memory(samples: float) -> int:
    """Memory to make a track profile of ``samples`` samples [bytes].

    For a measured file, ``samples`` is its number of lines: parsing it
    costs as much as holding it.
    """
    return int(_BASE + _PER_PROFILE_SAMPLE * samples)


def check_profile_memory(samples: float, what: str, change: str,
                         max_memory: int = DEFAULT_MAX_MEMORY) -> None:
    """Refuse, before it is made, a profile that alone exceeds the memory limit.

    Parameters
    ----------
    samples : float
        Its samples (a measured file: its lines) [-].
    what : str
        What it is, for the message ("the track profile, 2000 m at a spacing
        of 1e-06 m,").
    change : str
        What to change, for the message.
    max_memory : int
        The limit [bytes].

    Raises
    ------
    InputError
        With the estimate, the limit and what to change.
    """
    check_limit_above_base(max_memory)
    memory = profile_memory(samples)
    if memory > max_memory:
        raise InputError(
            f"{what} has {samples:.3g} samples and would need about "
            f"{_gib(memory)} of memory, above the limit of {_gib(max_memory)}; "
            f"{change}, or raise the limit (railride run/sweep/validate "
            "--max-memory GIB)")


def estimate_element_study(kept_results: int, rig_runs: int,
                           steps_per_cycle: int) -> ResourceEstimate:
    """Estimate an element study's memory.

    Parameters
    ----------
    kept_results : int
        Rig results kept for the figures (loops and sweep points) [-].
    rig_runs : int
        Rig runs at most at once [-].
    steps_per_cycle : int
        Time steps per cycle of the rigs [-].
    """
    memory = (_BASE + _PER_RIG_STEP * kept_results * (steps_per_cycle + 1)
              + _RIG_WORK_PER_STEP * rig_runs * steps_per_cycle)
    return ResourceEstimate(int(memory), 0)


def max_workers() -> int:
    """Most worker processes a sweep may start: :data:`WORKERS_PER_CPU` x CPUs."""
    return WORKERS_PER_CPU * (os.cpu_count() or 1)


def check_workers(workers, name: str = "workers") -> int:
    """A sweep's worker count: an integer from 1 to :func:`max_workers`.

    Raises
    ------
    InputError
        For a count that is not an integer, below 1 or above the cap.
    """
    from ...errors import InputTypeError

    cap = max_workers()
    allowed = (f"allowed: an integer from 1 to {cap} ({WORKERS_PER_CPU} x the "
               f"{os.cpu_count() or 1} CPU(s) of this machine: more processes add "
               "memory, not speed)")
    if isinstance(workers, bool) or not isinstance(workers, int):
        raise InputTypeError(f"{name}={workers!r} is invalid; {allowed}")
    if not 1 <= workers <= cap:
        raise InputError(f"{name}={workers!r} is invalid; {allowed}")
    return workers


def _gib(n: float) -> str:
    return f"{n / 2**30:.3g} GiB"


def check_limit_above_base(max_memory: int) -> None:
    """Refuse a memory limit below what railride needs before any run [bytes].

    Raises
    ------
    InputError
        Naming the limit and the floor (the interpreter and the libraries),
        where nothing a scenario sets would help.
    """
    if max_memory <= _BASE:
        raise InputError(
            f"the memory limit of {max_memory / 2**30:.4g} GiB is not above the "
            f"{_gib(_BASE)} any run needs before its own data (the interpreter, "
            "numpy, scipy, Exudyn, matplotlib); allowed: a limit above that "
            "(railride run/sweep/validate --max-memory GIB)")


def check_resources(estimate: ResourceEstimate, max_memory: int = DEFAULT_MAX_MEMORY,
                    results: str | Path | None = None, what: str = "the run",
                    change: str = "shorten the distance, raise the output_step "
                    "or a profile's spacing", shared_by: int = 1) -> None:
    """Refuse a run whose estimate exceeds the memory limit or the free disk.

    Parameters
    ----------
    estimate : ResourceEstimate
        What the run is estimated to need.
    max_memory : int
        The memory limit [bytes].
    results : str or pathlib.Path, optional
        Results root, to check the free disk space for the output.
    what, change : str
        What is estimated and what to change, for the message.
    shared_by : int
        Runs held at once (a sweep's local worker processes), each with its
        share of ``max_memory``.

    Raises
    ------
    InputError
        With the estimate, the limit and what to change.
    """
    check_limit_above_base(max_memory)
    if shared_by > 1 and estimate.memory * shared_by > max_memory:
        raise InputError(
            f"{what} would need about {_gib(estimate.memory)} of memory in each of "
            f"{shared_by} worker processes at once, {_gib(estimate.memory * shared_by)}"
            f" in all, above the limit of {_gib(max_memory)}; fewer workers, {change}"
            ", or raise the limit (railride run/sweep/validate --max-memory GIB)")
    if estimate.memory > max_memory:
        raise InputError(
            f"{what} would need about {_gib(estimate.memory)} of memory, above "
            f"the limit of {_gib(max_memory)}; {change}, or raise the limit "
            "(railride run/sweep/validate --max-memory GIB)")
    if results is not None and estimate.output:
        folder = Path(results)
        while not folder.exists() and folder != folder.parent:
            folder = folder.parent
        free = shutil.disk_usage(folder).free
        if estimate.output > free:
            raise InputError(
                f"the run would write about {_gib(estimate.output)} but {folder} "
                f"has {_gib(free)} free; free some space or shorten the run")
