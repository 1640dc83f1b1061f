"""The shortest nonnegative shaper on a Ts grid: n_min by one LP on HiGHS (paper §V, step 1).

min Σ i·h_i (the earliest mass) s.t. A h = b, h ≥ 0 over N ≥ n_min taps, by column generation
(``WorkingSetLP``): HiGHS holds a working set of columns, every k-th tap at first (a coarse
grid); the neighbourhood of each vertex's support joins on ever finer subgrids, then any
column whose reduced cost is negative, until none is. The vertex's last nonzero is a candidate
length L (the earliest-mass vertex almost always ends at n_min); L − 1 is then proven
infeasible — by a Farkas certificate read off the vertex's basis (``last_tap_needed``), else by
solving L − 1 (HiGHS's Farkas ray, checked against all columns) — or found feasible with a
shorter vertex, and so on (``shortest``). A design costs two or three warm-started HiGHS runs.

``ColumnLP`` holds all columns (lengths set by column bounds): the independent check of the
tests and the fallback (``coarse_to_fine``) if HiGHS ever leaves a working set undecided.
"""

from __future__ import annotations

import contextlib
import math
import os

import highspy
import numpy as np

FEASIBILITY_TOL = 1e-9  # on the unit-norm constraint rows
#: The coarsest subgrid has at least this many columns (fewer would rarely be feasible).
COARSE_COLUMNS = 64
#: A vertex's support brings at most this many taps around each of its columns per round.
NEAR_OFFSETS = 17


@contextlib.contextmanager
def quiet_stdout():
    """HiGHS prints its banner from C on the first ``Highs()`` of a process, whatever the
    options; it would corrupt ``--json`` output, so fd 1 is muted around the construction."""
    import sys

    sys.stdout.flush()
    saved = os.dup(1)
    try:
        with open(os.devnull, "w") as null:
            os.dup2(null.fileno(), 1)
            yield
    finally:
        os.dup2(saved, 1)
        os.close(saved)


_BANNER_SHOWN = False


def new_highs() -> highspy.Highs:
    """A silent HiGHS instance (its options as the shaper design needs them)."""
    global _BANNER_SHOWN
    if _BANNER_SHOWN:
        h = highspy.Highs()
    else:
        with quiet_stdout():
            h = highspy.Highs()
        _BANNER_SHOWN = True
    for k, v in (("output_flag", False), ("primal_feasibility_tolerance", 1e-10),
                 ("dual_feasibility_tolerance", 1e-10), ("threads", 1), ("presolve", "off")):
        h.setOptionValue(k, v)
    return h


class ColumnLP:
    """min cᵀh s.t. A h = b, h ≥ 0 on one HiGHS model; ``free(mask)`` switches columns on/off."""

    def __init__(self, A: np.ndarray, b: np.ndarray, cost: np.ndarray | None = None) -> None:
        m, n = A.shape
        self.A, self.b, self.n_cols = A, b, n
        self.h = new_highs()
        c = np.zeros(n) if cost is None else np.asarray(cost, float)
        self.on = np.ones(n, bool)
        self.h.passModel(n, m, m * n, int(highspy.MatrixFormat.kColwise),
                         int(highspy.ObjSense.kMinimize), 0.0, c, np.zeros(n),
                         np.full(n, highspy.kHighsInf), b, b,
                         np.arange(0, m * n + 1, m, dtype=np.int32),
                         np.tile(np.arange(m, dtype=np.int32), n),
                         np.ascontiguousarray(A.T).ravel(), np.zeros(n, np.int32))

    def free(self, on: np.ndarray) -> None:
        """Columns where ``on`` is True may be > 0, the others are fixed to 0."""
        changed = np.flatnonzero(on != self.on).astype(np.int32)
        if changed.size:
            upper = np.where(on[changed], highspy.kHighsInf, 0.0)
            self.h.changeColsBounds(changed.size, changed, np.zeros(changed.size), upper)
            self.on = on.copy()

    def run(self) -> np.ndarray | None:
        """The polished vertex (all n_cols entries), or None if infeasible."""
        self.h.run()
        if self.h.getModelStatus() != highspy.HighsModelStatus.kOptimal:
            return None
        h = np.asarray(self.h.getSolution().col_value)
        n = int(np.flatnonzero(self.on)[-1]) + 1 if self.on.any() else 0
        out = polish(self.A[:, :n], self.b, h[:n])
        if out is None:
            return None
        return np.concatenate([out, np.zeros(self.n_cols - n)])


def polish(A: np.ndarray, b: np.ndarray, h: np.ndarray) -> np.ndarray | None:
    """Re-solve the equalities exactly on the solver's support; None if that breaks h ≥ 0 or
    the residual stays above tolerance (a solver-tolerance 'feasible' that is not)."""
    support = np.flatnonzero(h > 1e-12 * max(1.0, np.max(h)))
    if support.size == 0:
        return None
    sol = _solve_on(A[:, support], b)
    out = np.zeros_like(h)
    out[support] = sol
    if np.min(out) < -1e-12 or np.max(np.abs(A @ out - b)) > FEASIBILITY_TOL:
        out = np.maximum(h, 0.0)  # keep the solver's point if the re-solve is worse
        if np.max(np.abs(A @ out - b)) > 1e2 * FEASIBILITY_TOL:
            return None
    return np.maximum(out, 0.0)


def _solve_on(As: np.ndarray, b: np.ndarray) -> np.ndarray:
    """The (least-squares) solution of As x = b: LU when As is square (a vertex: one nonzero
    per row; ``polish`` checks the residual), else the SVD."""
    if As.shape[0] == As.shape[1]:
        with np.errstate(all="ignore"):
            try:
                x = np.linalg.solve(As, b)
            except np.linalg.LinAlgError:
                x = None
        if x is not None and np.all(np.isfinite(x)):
            return x
    return np.linalg.lstsq(As, b, rcond=None)[0]


def last_tap_needed(A: np.ndarray, b: np.ndarray, taps: np.ndarray) -> bool:
    """True if the vertex ``taps`` proves that no h ≥ 0 with A h = b ends before its last
    nonzero tap L − 1 (False: not proven, ask HiGHS).

    Its basis B = A[:, support] (m columns, a nondegenerate vertex) gives the row
    y = B⁻ᵀ e_L of the basis inverse that the dual simplex would pivot on: yᵀA_j = 0 on the
    other basic columns and yᵀb = h_{L−1} > 0. Then, as for HiGHS's Farkas ray in
    ``WorkingSetLP``, any h ≥ 0 on the columns j < L − 1 has (Σh = 1, the DC row)
    yᵀb = Σ_j (yᵀA_j) h_j ≤ max_j yᵀA_j, so max_j yᵀA_j < yᵀb rules them all out. This is
    the proof HiGHS would find in no iterations from this basis, without a solver run (its
    fixed cost is most of a small LP's time); ours because it reuses our vertex."""
    m = A.shape[0]
    end = length_of(taps)
    support = np.flatnonzero(taps[:end] > 0)
    if support.size != m or taps[end - 1] < 1e-9 or end < 2:
        return False  # degenerate or a tiny last tap: not decided here
    e = np.zeros(m)
    e[-1] = 1.0
    try:
        y = np.linalg.solve(A[:, support].T, e)
    except np.linalg.LinAlgError:
        return False
    yb = float(b @ y)
    # margin: HiGHS's certificate tolerance, and the dot products' rounding (|A_ij| <= 1)
    margin = max(1e-9 * abs(yb), 1e-13 * float(np.abs(y).sum()))
    return yb > margin and float(np.max(y @ A[:, :end - 1])) < yb - margin


def length_of(h: np.ndarray) -> int:
    """1 + the index of the last nonzero tap."""
    return int(np.flatnonzero(h > 0)[-1]) + 1


class WorkingSetLP:
    """min cᵀh s.t. A h = b, h ≥ 0 over the columns j < ``end``, by column generation on one
    HiGHS model that holds only a working set of columns (a coarse subgrid at first).

    A vertex of the working set is optimal for all columns when no reduced cost
    c_j − A_jᵀy is negative (y: the row duals); otherwise the most negative columns join and
    HiGHS goes on from its basis. Infeasibility of the working set holds for all columns when
    HiGHS's Farkas ray y (Aᵀy ≤ 0 on the set, bᵀy > 0) keeps max_j A_jᵀy < bᵀy over all of them:
    with Σh = 1 (the DC row), bᵀy = Σ_j (A_jᵀy) h_j ≤ max_j A_jᵀy for any h ≥ 0.
    """

    def __init__(self, A: np.ndarray, b: np.ndarray, cost: np.ndarray, cols: np.ndarray,
                 highs: highspy.Highs | None = None) -> None:
        self.A, self.b, self.c = A, b, np.asarray(cost, float)
        m = A.shape[0]
        self.cols = np.asarray(cols, np.int64)
        self.in_model = np.zeros(A.shape[1], bool)
        self.in_model[self.cols] = True
        self.on = np.ones(self.cols.size, bool)
        # column starts and row indices of dense columns (sliced for any number of them)
        self.starts = np.arange(0, m * A.shape[1], m, dtype=np.int32)
        self.rows = np.tile(np.arange(m, dtype=np.int32), A.shape[1])
        # ``highs``: an instance of an LP no longer needed (``passModel`` replaces its model,
        # basis and solution; constructing one costs as much as a small LP's run)
        self.h = new_highs() if highs is None else highs
        # primal simplex: joining columns keep the basis primal feasible, so it goes straight on
        self.h.setOptionValue("simplex_strategy", 4)
        n = self.cols.size
        self.h.passModel(n, m, m * n, int(highspy.MatrixFormat.kColwise),
                         int(highspy.ObjSense.kMinimize), 0.0, self.c[self.cols], np.zeros(n),
                         np.full(n, highspy.kHighsInf), b, b,
                         np.arange(0, m * n + 1, m, dtype=np.int32), self.rows[:m * n],
                         np.ascontiguousarray(A[:, self.cols].T).ravel(), np.zeros(n, np.int32))
        self.end = A.shape[1]
        self.radius = 0  # > 0: entering columns bring their support's neighbourhood along

    def add(self, js: np.ndarray) -> None:
        """Columns ``js`` (not yet in the model) join the working set."""
        m, k = self.A.shape[0], js.size
        self.h.addCols(k, self.c[js], np.zeros(k), np.full(k, highspy.kHighsInf), m * k,
                       self.starts[:k], self.rows[:m * k],
                       np.ascontiguousarray(self.A[:, js].T).ravel())
        self.cols = np.concatenate([self.cols, js])
        self.on = np.concatenate([self.on, np.ones(k, bool)])
        self.in_model[js] = True

    def _near_support(self, x: np.ndarray, end: int) -> np.ndarray:
        """Columns near the support of the vertex ``x`` (the model's columns), not yet in the
        model: every step-th tap within ``radius`` of it (where the finer grid's optimum
        lies), at most ``NEAR_OFFSETS`` per support column; the radius becomes step − 1.
        (Every tap at once on a 10 ms grid: each HiGHS run has a fixed cost.)"""
        support = self.cols[x > 0]
        step = max(1, -(-(2 * self.radius + 1) // NEAR_OFFSETS))
        offsets = np.arange(-self.radius, self.radius + 1)
        offsets = offsets[offsets % step == 0]
        near = (support[:, None] + offsets).ravel()
        mask = np.zeros(end, bool)
        mask[near[(near >= 0) & (near < end)]] = True
        self.radius = step - 1
        return np.flatnonzero(mask & ~self.in_model[:end])

    def _set_end(self, end: int) -> None:
        on = self.cols < end
        changed = np.flatnonzero(on != self.on).astype(np.int32)
        if changed.size:
            upper = np.where(on[changed], highspy.kHighsInf, 0.0)
            self.h.changeColsBounds(changed.size, changed, np.zeros(changed.size), upper)
            self.on = on
        self.end = end

    def solve(self, end: int, max_rounds: int = 200) -> tuple[bool, np.ndarray | None]:
        """(decided, taps of length ``end`` or None if infeasible); decided is False when
        HiGHS reported neither optimal nor infeasible (the caller then uses the full LP)."""
        self._set_end(end)
        A, b = self.A[:, :end], self.b
        for _ in range(max_rounds):
            self.h.run()
            status = self.h.getModelStatus()
            if status == highspy.HighsModelStatus.kOptimal:
                solution = self.h.getSolution()
                x, y = np.asarray(solution.col_value), np.asarray(solution.row_dual)
                score = y @ A - self.c[:end]  # > 0: a column that lowers the cost
                tol = 1e-10
            elif status == highspy.HighsModelStatus.kInfeasible:
                _, has_ray, ray = self.h.getDualRay()
                if not has_ray:
                    return False, None
                y = np.asarray(ray)
                if b @ y < 0:
                    y = -y
                score = y @ A - b @ y  # ≥ 0: a column the certificate does not exclude
                tol = -1e-9 * abs(b @ y)
            else:
                return False, None
            score[self.in_model[:end]] = -np.inf
            enter = np.flatnonzero(score > tol)
            if enter.size == 0:
                if status != highspy.HighsModelStatus.kOptimal:
                    return True, None
                taps = np.zeros(end)
                taps[self.cols[self.on]] = x[self.on]
                return True, polish(A, b, taps)
            if enter.size > 2 * A.shape[0]:
                enter = enter[np.argpartition(-score[enter], 2 * A.shape[0])[:2 * A.shape[0]]]
            if self.radius > 0 and status == highspy.HighsModelStatus.kOptimal:
                near = self._near_support(x, end)
                enter = np.union1d(enter, near) if enter.size else near
            self.add(np.sort(enter))
        return False, None


def working_set_lp(A: np.ndarray, b: np.ndarray, highs: highspy.Highs | None = None
                   ) -> WorkingSetLP:
    """The earliest-mass LP (cost i/N on tap i) over A's N columns, starting from every k-th
    column (about ``COARSE_COLUMNS`` of them) and their neighbourhoods as they are needed;
    on ``highs`` if given (see ``WorkingSetLP``)."""
    n_cols = A.shape[1]
    k = max(1, n_cols // COARSE_COLUMNS)
    lp = WorkingSetLP(A, b, np.arange(n_cols) / n_cols, np.arange(0, n_cols, k), highs)
    lp.radius = k - 1
    return lp


def shortest(lp: WorkingSetLP) -> tuple[int, np.ndarray] | None:
    """(n_min, its earliest-mass taps) over the LP's columns, or None if even all are
    infeasible.

    The earliest-mass vertex over all N columns ends at a candidate length L; L − 1 is then
    solved and found infeasible (the proof), or feasible with a shorter vertex, and so on.
    ``lp`` may have solved before (a warm start: its basis and columns are kept). Falls back to
    ``coarse_to_fine`` on the full model if HiGHS leaves a working set undecided."""
    n_cols = lp.A.shape[1]
    decided, best = lp.solve(n_cols)
    if not decided:
        return coarse_to_fine(ColumnLP(lp.A, lp.b, lp.c))
    if best is None:
        return None
    end = length_of(best)
    while end > 1:  # prove that one tap fewer is infeasible
        if last_tap_needed(lp.A, lp.b, best):
            break
        decided, h = lp.solve(end - 1)
        if not decided:
            return coarse_to_fine(ColumnLP(lp.A, lp.b, lp.c))
        if h is None:
            break
        best, end = h, length_of(h)
    return end, best[:end]


def coarse_to_fine(lp: ColumnLP) -> tuple[int, np.ndarray] | None:
    """(n_min, its earliest-mass taps) on ``lp``'s columns, or None if even all of them are
    infeasible."""
    idx = np.arange(lp.n_cols)
    k = 1 << max(0, int(math.log2(max(1, lp.n_cols // COARSE_COLUMNS))))
    end, best = lp.n_cols, None
    while k >= 1:  # coarse to fine: every k-th tap, then every k/2-th, ...
        lp.free((idx < end) & (idx % k == 0))
        h = lp.run()
        if h is not None:
            best, end = h, length_of(h)
        k //= 2
    if best is None:
        return None
    while end > 1:  # prove that one tap fewer is infeasible
        lp.free(idx < end - 1)
        h = lp.run()
        if h is None:
            break
        best, end = h, length_of(h)
    return end, best[:end]
