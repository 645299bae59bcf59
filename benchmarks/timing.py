"""Timing helper shared by the benchmark scripts."""

import statistics
import time


def timed(function, repeat):
    """Median wall time of ``repeat`` calls [s], and the last call's result."""
    times, result = [], None
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result
