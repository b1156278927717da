"""``python -m drapecap``."""

import sys

from .core.threads import single_threaded_blas

single_threaded_blas()  # before anything imports numpy

from .cli import main  # noqa: E402

sys.exit(main())
