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


_LOCK = threading.Lock()
_users = 0  # designs (of any thread) inside ``one_blas_thread``
_limiter = None


@contextlib.contextmanager
def one_blas_thread() -> Iterator[None]:
    """A context in which numpy's and scipy's BLAS/LAPACK run on one thread.

    The limit is process-wide, so it is set when the first user enters and restored when the
    last one leaves, whichever thread they run in and however they nest (``design`` around
    ``time_optimal`` and ``h2_optimal`` limits once: each limit and restore costs tens of µs,
    a fair part of a 10 ms-grid design)."""
    global _users, _limiter
    with _LOCK:
        if _users == 0:
            _limiter = _controller().limit(limits=1, user_api="blas")
        _users += 1
    try:
        yield
    finally:
        with _LOCK:
            _users -= 1
            if _users == 0:
                _limiter.restore_original_limits()
                _limiter = None
