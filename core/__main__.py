import sys

from .blas import one_thread

one_thread()                     # before numpy loads

from .cli import main  # noqa: E402

sys.exit(main())
