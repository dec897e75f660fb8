"""Timing and memory helpers shared by the benchmark scripts (seconds, MB)."""

import time
import tracemalloc


def best_of(fn, repeat=3):
    """``(seconds, result)``: the fastest of ``repeat`` calls of ``fn`` and the last call's result."""
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        out = fn()
        times.append(time.perf_counter() - t)
    return min(times), out


def peak_traced_bytes(fn) -> int:
    """Peak memory (bytes) that Python and numpy allocate during one call of ``fn`` (tracemalloc)."""
    tracemalloc.start()
    fn()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return peak
