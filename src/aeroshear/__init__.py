"""aeroshear — aeroelastic analysis and design of shear-deformable composite swept wings.

The small dense linear algebra used here (matrices of a few hundred rows) runs
fastest single-threaded; a multi-threaded BLAS on a shared machine was measured
to be 10-70x slower.  At import, BLAS is therefore limited to
``AEROSHEAR_BLAS_THREADS`` threads (default 1) through threadpoolctl.
"""

from __future__ import annotations

import os as _os

__version__ = "0.1.0"


def _limit_blas_threads() -> None:
    try:
        from threadpoolctl import threadpool_limits
    except ImportError:  # pragma: no cover - threadpoolctl is a dependency
        return
    import numpy  # noqa: F401  -- load every BLAS the package uses, then limit them all
    import scipy.linalg  # noqa: F401

    threads = int(_os.environ.get("AEROSHEAR_BLAS_THREADS", "1"))
    # BLAS libraries loaded later (CasADi's own OpenBLAS, loaded with its LAPACK plugin)
    # read this variable when they load
    _os.environ.setdefault("OPENBLAS_NUM_THREADS", str(threads))
    threadpool_limits(limits=threads, user_api="blas")


_limit_blas_threads()
