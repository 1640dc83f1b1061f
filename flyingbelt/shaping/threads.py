"""One BLAS thread while designing: the design's matrices are thin (n × ~10), and OpenBLAS's
threads on a busy machine cost far more than they save (a 1 ms-grid design took 7× longer)."""

from __future__ import annotations

import contextlib
import functools

from threadpoolctl import ThreadpoolController


@functools.cache
def _controller() -> ThreadpoolController:
    import scipy.linalg  # noqa: F401  (load LAPACK first, so that the controller sees it)

    return ThreadpoolController()


def one_blas_thread() -> contextlib.AbstractContextManager:
    """A context in which numpy's and scipy's BLAS/LAPACK run on one thread."""
    return _controller().limit(limits=1, user_api="blas")
