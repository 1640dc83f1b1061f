"""One BLAS thread while designing: the design's matrices are thin (n × ~10), and OpenBLAS's
threads on a busy machine cost far more than they save (a 1 ms-grid design took 7× longer)."""

from __future__ import annotations

import contextlib
import functools
import threading
from collections.abc import Iterator

from threadpoolctl import ThreadpoolController


@functools.cache
def _controller() -> ThreadpoolController:
    import scipy.linalg  # noqa: F401  (load LAPACK first, so that the controller sees it)

    return ThreadpoolController()


_DEPTH = threading.local()


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """A context in which numpy's and scipy's BLAS/LAPACK run on one thread. Nested uses
    (``design`` around ``time_optimal`` and ``h2_optimal``) limit the threads once: each
    limit and restore costs tens of µs, a fair part of a 10 ms-grid design."""
    depth = getattr(_DEPTH, "n", 0)
    _DEPTH.n = depth + 1
    try:
        if depth:
            yield
        else:
            with _controller().limit(limits=1, user_api="blas"):
                yield
    finally:
        _DEPTH.n = depth
