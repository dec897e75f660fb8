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


def usage(doc: str, argv, options=()) -> None:
    """Exit with ``doc`` on ``-h`` / ``--help``, or with an error on an option not in ``options``; else return.

    A benchmark overwrites its results when it runs: asking for help must not run it.
    """
    import sys

    if any(a in ("-h", "--help") for a in argv):
        print(doc.strip())
        sys.exit(0)
    unknown = [a for a in argv if a.startswith("-") and a not in options]
    if unknown:
        print(f"unknown option {unknown[0]} (options: {', '.join(options) or 'none'}; --help)", file=sys.stderr)
        sys.exit(2)
