import os
import sys

# A figure is many small matrix products, for which BLAS threads only add synchronisation
# (BENCHMARKS.md §7): one thread, unless the caller says otherwise. Set before numpy loads.
for _var in ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_var, "1")

from .cli import main  # noqa: E402

sys.exit(main())
