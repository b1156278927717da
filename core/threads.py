"""Thread counts of the numeric libraries, for the command-line entry points (before numpy loads).

The tracker's linear algebra is on small matrices: a second OpenBLAS thread only spins. On the walk's frames
61-95 it took 1 m 44 s of system time (user + sys 5 m 35 s against 3 m 25 s with one thread) for no gain in wall
time (3 m 29 s against 3 m 23 s; docs/BENCHMARKS.md, "Speed of the tracker"), and it halves what a second job on a
2-core machine gets.
"""

from __future__ import annotations

import os

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_blas() -> None:
    """One BLAS thread unless the user set the variable; only acts before numpy is first imported."""
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
