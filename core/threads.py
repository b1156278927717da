"""Thread counts of the numeric libraries, for the command-line entry points (before numpy loads).

The tracker's linear algebra is on small matrices: a second OpenBLAS thread only spins. On the 60-frame
walk (bench_tracker, 35 frames) it took 1 m 44 s of system time and 29 % more CPU for no gain in wall time
(3.29 s per steady frame with it, 3.21 s without; docs/BENCHMARKS.md, "Speed per stage"), and it halves what a
second job on a 2-core machine gets.
"""

from __future__ import annotations

import os

BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def single_threaded_blas() -> None:
    """One BLAS thread unless the user set the variable; only acts before numpy is first imported."""
    for name in BLAS_THREAD_VARIABLES:
        os.environ.setdefault(name, "1")
