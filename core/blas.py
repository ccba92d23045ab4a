"""One BLAS thread, for the command line and the benchmarks (no numpy here: call before it loads).

A figure is many small matrix products, for which BLAS threads only add
synchronisation (BENCHMARKS.md §7). A caller's own setting is kept.
"""

import os


def one_thread() -> None:
    for var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
        os.environ.setdefault(var, "1")
