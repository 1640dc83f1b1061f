"""Per-(modes, Ts) caches for repeated designs (sliders, sweeps over s_f): the constant
constraint matrices and the n_min LP with its last basis (the next search starts warm). The
condition rows are computed once, a little longer than asked: the LP's and the H2 problem's
rows are prefixes of them. The results are not cached: every design still solves its LP and
QP, proves n_min and checks the constraints; only the work of setting them up again is saved.
"""

from __future__ import annotations

import functools
import threading
from collections import OrderedDict

import highspy
import numpy as np

from flyingbelt.modes import ModalSet
from flyingbelt.shaping.conditions import condition_rows, equality_from_rows
from flyingbelt.shaping.lp import WorkingSetLP, working_set_lp

MAX_ENTRIES = 8  # designs kept (a 1 ms-grid entry holds ~1 MB of matrices)
#: The condition rows are computed this much longer than asked (the H2 problem after the LP
#: asks for n_min (1 + s_f) taps, usually a little more than the LP's columns).
ROOM = 1.2

_ROWS: OrderedDict[tuple, np.ndarray] = OrderedDict()
_ROWS_LOCK = threading.Lock()


def rows(modes: ModalSet, ts_s: float, n: int) -> np.ndarray:
    """``condition_rows(modes, n, ts_s)``: a view of the first n columns of cached rows."""
    key = (modes, float(ts_s))
    with _ROWS_LOCK:
        full = _ROWS.get(key)
        if full is None or full.shape[1] < n:
            full = _ROWS[key] = condition_rows(modes, max(n, int(ROOM * n)), ts_s)
            full.setflags(write=False)
            while len(_ROWS) > MAX_ENTRIES:
                _ROWS.popitem(last=False)
        _ROWS.move_to_end(key)
    return full[:, :n]


@functools.lru_cache(maxsize=2 * MAX_ENTRIES)
def equality(modes: ModalSet, n: int, ts_s: float) -> tuple[np.ndarray, np.ndarray]:
    """``equality_system(modes, n, ts_s)``, computed once (read-only arrays)."""
    A, b = equality_from_rows(rows(modes, ts_s, n))
    A.setflags(write=False)
    b.setflags(write=False)
    return A, b


_LPS: OrderedDict[tuple, WorkingSetLP] = OrderedDict()
#: One design at a time uses a cached LP (a HiGHS model is not thread-safe).
LP_LOCK = threading.Lock()
#: HiGHS instances of forgotten LPs, for the next new LP (a new model replaces theirs).
_SPARE_HIGHS: list[highspy.Highs] = []
MAX_SPARE = 2


def n_min_lp(modes: ModalSet, ts_s: float, n_cols: int) -> WorkingSetLP:
    """The n_min LP over ``n_cols`` taps, reused (with its basis) while it stays cached.
    Call with ``LP_LOCK`` held."""
    key = (modes, float(ts_s), int(n_cols))
    lp = _LPS.get(key)
    if lp is None:
        spare = _SPARE_HIGHS.pop() if _SPARE_HIGHS else None
        lp = _LPS[key] = working_set_lp(*equality(modes, n_cols, ts_s), spare)
        while len(_LPS) > MAX_ENTRIES:
            _forget(_LPS.popitem(last=False)[1])
    _LPS.move_to_end(key)
    return lp


def _forget(lp: WorkingSetLP) -> None:
    if len(_SPARE_HIGHS) < MAX_SPARE:
        _SPARE_HIGHS.append(lp.h)


def clear() -> None:
    """Forget everything cached (the next design starts cold; only the HiGHS instances are
    kept, for the next new models)."""
    equality.cache_clear()
    with _ROWS_LOCK:
        _ROWS.clear()
    with LP_LOCK:
        while _LPS:
            _forget(_LPS.popitem()[1])
