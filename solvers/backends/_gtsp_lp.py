r"""The LP relaxation of the ``"gtsp"`` back-end on one HiGHS object: its cut rows, reduced-cost fixing,
the purge of slack rows and one separation round of every cut family (Fischetti, Salazar & Toth
1997, §3); shared by the root cut loop and the branch-and-cut tree; not a back-end itself.

Model columns are the links of :class:`~solvers.backends._gtsp_model.GtspCutModel` then the node
variables ``y``; a column fixed at 0 by reduced costs is deleted from HiGHS (``position`` maps model
columns to HiGHS columns, ``-1`` once deleted).  Every cut is a row ``<= upper`` over model columns.
"""

from __future__ import annotations

import time

import numpy as np
import scipy.sparse as sp

from ._gtsp_model import GtspCutModel, gsec_by_gomory_hu, violated_cluster_combs
from ._shared import configured_highs, run_lp

__all__ = ["CUT_FAMILIES", "GtspLP", "proves"]

#: in the tree, build the Gomory–Hu tree of the generalised subtour cuts only in rounds where no other
#: family is violated.
TREE_GSEC_ALONE = True

#: at the root, the Gomory–Hu tree's generalised subtour cuts first, the exact pair separation only
#: when they find none.
ROOT_GOMORY_HU = False

#: in the tree, the exact pair separation of the generalised subtour cuts where the Gomory–Hu tree
#: finds none.
TREE_EXACT_GSEC = True

#: The cut families of the ``"gtsp"`` LP, in the order of ``GtspLP.counts``.
CUT_FAMILIES = ("subtour", "fan", "gsec", "blossom", "comb")

#: separate the cluster graph's combs (:func:`~solvers.backends._gtsp_model.violated_cluster_combs`)
#: in rounds where the blossoms find none.
COMBS = True


def proves(lb: float, ub: float, step: float) -> bool:
    """Whether the lower bound ``lb`` proves the tour of length ``ub`` optimal: with integer
    distances (``step`` 1) a bound above ``ub - 1`` does, else (``step`` 0) one at ``ub``."""
    tol = 1e-6 * max(1.0, abs(ub))
    return lb > ub - step + tol if step else lb >= ub - tol


class GtspLP:
    """The LP of ``model`` on HiGHS with ``remaining()`` seconds left (``None``: no limit).

    Examples
    --------
    >>> from solvers.forms import TourProblem
    >>> d = np.array([[0, 3, 4, 7, 8, 2], [3, 0, 6, 5, 3, 9], [4, 6, 0, 4, 2, 6],
    ...               [7, 5, 4, 0, 1, 7], [8, 3, 2, 1, 0, 4], [2, 9, 6, 7, 4, 0]], float)
    >>> cl = [np.array([0, 1]), np.array([2, 3]), np.array([4, 5])]
    >>> lp = GtspLP(GtspCutModel(TourProblem(d, clusters=cl), cl), None, 0, {}, lambda: None)
    >>> lp.run()
    'optimal'
    >>> lp.objective() <= 9.0
    True
    """

    def __init__(self, model: GtspCutModel, threads, seed, options, remaining):
        import highspy

        self.model = model
        self.remaining = remaining
        self.retries = 0  # LPs solved again from scratch (run)
        cost, A, lo, hi = model.base_lp()
        self.base = (cost, A, lo, hi)
        self.h = h = configured_highs(threads, seed, options, method="highs-gtsp")
        self.ncol = ncol = model.L + model.n
        self.inf = highspy.kHighsInf
        self.hs = highspy
        self.M = highspy.HighsModelStatus
        h.addVars(ncol, np.zeros(ncol), np.ones(ncol))
        h.changeColsCost(ncol, np.arange(ncol, dtype=np.int32), cost)
        Acsr = A.tocsr()
        h.addRows(A.shape[0], lo, hi, Acsr.nnz, Acsr.indptr[:-1].astype(np.int32), Acsr.indices.astype(np.int32),
                  Acsr.data)
        h.setOptionValue("presolve", "off")
        self.nbase = A.shape[0]
        self.counts = {k: 0 for k in CUT_FAMILIES}
        self.cut_upper: list[np.ndarray] = []  # right-hand sides of the cut rows, in HiGHS's order
        self.pool: list = []  # the cut rows (model columns, values, upper), in HiGHS's order
        self.fixed = np.zeros(ncol, dtype=bool)  # columns fixed at 0 by reduced costs (deleted from HiGHS)
        self.position = np.arange(ncol)  # HiGHS column of every model column, -1 once deleted
        self.slack_age = np.zeros(0, dtype=np.int64)  # consecutive LP rounds each cut row has been slack
        self.gsec_start = 0
        self.lp_seconds = 0.0
        self.cluster_order = None  # the incumbent's cluster sequence (segments for the combs)
        m = model.m
        self.npairs = m * (m - 1) // (2 if model.symmetric else 1)

    # ------------------------------------------------------------------ rows
    def add_rows(self, kind, rows) -> None:
        """Append ``(columns, values, upper)`` rows ``<= upper`` in one call."""
        if not rows:
            return
        original = list(rows)
        fixed, position = self.fixed, self.position
        # a column fixed at 0 by reduced costs is 0 in every tour still wanted: leave it out
        rows = [(position[c[~fixed[c]]], v[~fixed[c]], u) for c, v, u in rows]
        starts = np.cumsum([0] + [r[0].size for r in rows])[:-1].astype(np.int32)
        cols = np.concatenate([r[0] for r in rows]).astype(np.int32)
        vals = np.concatenate([r[1] for r in rows]).astype(float)
        up = np.array([r[2] for r in rows], dtype=float)
        self.h.addRows(len(rows), np.full(len(rows), -self.inf), up, cols.size, starts, cols, vals)
        self.cut_upper.append(up)
        self.pool.extend(original)
        self.counts[kind] += len(rows)

    def cuts_message(self) -> str:
        return ", ".join(f"{v} {k}" for k, v in self.counts.items() if v) or "no"

    def purge_slack_cuts(self, max_age=8) -> None:
        """Delete the cut rows that have been slack for ``max_age`` LP rounds in a row (the LP stays
        small; a deleted cut is separated again if it is ever violated)."""
        if not max_age:
            return
        upper = np.concatenate(self.cut_upper) if self.cut_upper else np.zeros(0)
        if self.slack_age.size < upper.size:
            self.slack_age = np.concatenate([self.slack_age, np.zeros(upper.size - self.slack_age.size, np.int64)])
        activity = np.asarray(self.h.getSolution().row_value)[self.nbase:]
        self.slack_age = np.where(activity < upper - 1e-6, self.slack_age + 1, 0)
        old = np.flatnonzero(self.slack_age >= max_age)
        if old.size:
            self.h.deleteRows(old.size, (self.nbase + old).astype(np.int32))
            self.slack_age = np.delete(self.slack_age, old)
            self.cut_upper[:] = [np.delete(upper, old)]
            gone = set(old.tolist())
            self.pool[:] = [row for r, row in enumerate(self.pool) if r not in gone]

    # ------------------------------------------------------------------ columns
    def fix_by_reduced_cost(self, ub, step, lagrangian=None) -> None:
        """Fix to 0 every column whose reduced cost at the last solve's duals lifts the Lagrangian bound
        :math:`L` (:meth:`lagrangian_bound`, or ``lagrangian``, its value taken before rows were deleted)
        above the room below the incumbent ``ub`` (``L + d_j > ub - step``): it is 0 in every strictly
        better solution."""
        bound, d = self.lagrangian_bound() if lagrangian is None else lagrangian
        rc = np.full(self.ncol, -np.inf)
        rc[~self.fixed] = d
        room = ub - step - bound + 1e-6 * max(1.0, abs(ub))
        fix = np.flatnonzero(rc > room)
        if fix.size:
            self.h.deleteCols(fix.size, self.position[fix].astype(np.int32))
            self.fixed[fix] = True
            self.position[:] = -1
            self.position[~self.fixed] = np.arange(int((~self.fixed).sum()))

    def lagrangian_bound(self) -> tuple[float, np.ndarray]:
        r"""``(L, d)``: a lower bound on the LP over HiGHS's columns with their current bounds, and the
        reduced costs :math:`d = c - A^\top \pi` of those columns, at the row duals :math:`\pi` of the last
        solve, each clipped to the sign its row allows (:math:`\ge 0` on a finite lower side, :math:`\le 0`
        on a finite upper side):

        .. math:: L = \sum_r \pi_r^+ \ell_r + \pi_r^- u_r + \sum_j \min(d_j l_j, d_j u_j).

        It holds for any such multipliers, so unlike the LP's objective it does not depend on HiGHS's
        solution being optimal to the last digit (a simplex point within the dual tolerances can overstate
        the minimum); the tree prunes, and the root fixes columns, with it."""
        lp = self.h.getLp()
        nrow, ncol = int(lp.num_row_), int(lp.num_col_)
        pi = np.zeros(nrow)
        d_hi = np.asarray(self.h.getSolution().row_dual, dtype=float)[:nrow]
        pi[: d_hi.size] = d_hi
        lo, up = np.asarray(lp.row_lower_, dtype=float), np.asarray(lp.row_upper_, dtype=float)
        pos = np.where(np.isfinite(lo), np.maximum(pi, 0.0), 0.0)
        neg = np.where(np.isfinite(up), np.minimum(pi, 0.0), 0.0)
        A = lp.a_matrix_
        kind = sp.csr_matrix if A.format_ == self.hs.MatrixFormat.kRowwise else sp.csc_matrix
        A = kind((np.asarray(A.value_), np.asarray(A.index_), np.asarray(A.start_)), shape=(nrow, ncol))
        d = np.asarray(lp.col_cost_, dtype=float) - A.T @ (pos + neg)
        cl, cu = np.asarray(lp.col_lower_, dtype=float), np.asarray(lp.col_upper_, dtype=float)
        rows = pos @ np.where(np.isfinite(lo), lo, 0.0) + neg @ np.where(np.isfinite(up), up, 0.0)
        return float(rows + np.where(d > 0, d * cl, d * cu).sum()), d

    def set_bounds(self, cols, lo, hi) -> None:
        """Bounds of the model columns ``cols`` (those not deleted)."""
        cols = np.asarray(cols, dtype=np.int64)
        keep = ~self.fixed[cols]
        if keep.any():
            idx = self.position[cols[keep]].astype(np.int32)
            self.h.changeColsBounds(idx.size, idx, np.asarray(lo, float)[keep], np.asarray(hi, float)[keep])

    # ------------------------------------------------------------------ solving
    def run(self) -> str:
        """Solve (warm start); ``"optimal"``, ``"infeasible"``, ``"time"`` or HiGHS's status text.  A solve
        that ends neither optimal nor at the time limit (infeasible included) is repeated once from scratch
        (:func:`~solvers.backends._shared.run_lp`); ``self.retries`` counts the repeats."""
        rem = self.remaining()
        if rem is not None:  # HiGHS's time_limit counts the object's total run time, hence the offset
            if rem <= 0:
                return "time"
            self.h.setOptionValue("time_limit", float(self.h.getRunTime() + max(rem, 1e-3)))
        t = time.perf_counter()
        self.retries += run_lp(self.h)
        self.lp_seconds = time.perf_counter() - t
        return self.status()

    def status(self) -> str:
        """The status of the last solve (``"notset"`` once rows or columns changed after it: HiGHS then
        forgets the solve, and its duals no longer match the columns)."""
        st = self.h.getModelStatus()
        if st == self.M.kOptimal:
            return "optimal"
        if st == self.M.kInfeasible:
            return "infeasible"
        if st in (self.M.kTimeLimit, self.M.kInterrupt):
            return "time"
        if st == self.M.kNotset:
            return "notset"
        return self.h.modelStatusToString(st)

    def objective(self) -> float:
        return float(self.h.getInfo().objective_function_value)

    def solution_values(self) -> np.ndarray:
        """The LP solution over every model column (deleted ones are 0)."""
        x = np.zeros(self.ncol)
        x[~self.fixed] = np.asarray(self.h.getSolution().col_value)
        return x

    def out_of_time(self) -> bool:
        rem = self.remaining()
        return rem is not None and rem <= 0

    # ------------------------------------------------------------------ separation
    def separate_round(self, x, exact_gsec: bool = True) -> bool:
        """One round of separation at the LP point ``x``: cluster subtour cuts, fans, the cluster
        graph's blossoms (else its combs) and, when no cluster cut is violated, the generalised subtour
        elimination cuts: with ``exact_gsec`` (the root) the exact separation (one flow per cluster
        pair, in slices of about one LP solve's time, until a slice finds cuts or every pair has been
        examined), else (the tree's nodes) those of a Gomory–Hu tree of the visited nodes
        (:func:`~solvers.backends._gtsp_model.gsec_by_gomory_hu`), then the exact separation where
        these find none (:data:`TREE_EXACT_GSEC`), only when no other family is violated
        (:data:`TREE_GSEC_ALONE`).  Adds the rows; ``True`` when any was found."""
        model = self.model
        found = False
        masks = model.separate(x)
        if masks:
            self.add_rows("subtour", [model.cut_row(mask) for mask in masks])
            found = True
        fans = model.violated_fans(x)
        if fans:
            rows = []
            for v, k in fans[:4 * model.n]:
                idx = model.fan_row(v, k)
                rows.append((np.concatenate([idx, [model.L + v]]), np.concatenate([np.ones(idx.size), [-1.0]]), 0.0))
            self.add_rows("fan", rows)
            found = True
        blossoms = model.violated_cluster_blossoms(x)
        if blossoms:
            self.add_rows("blossom", blossoms)
            found = True
        elif COMBS and not masks:
            combs = violated_cluster_combs(model, x, self.cluster_order)
            if combs:
                self.add_rows("comb", combs)
                found = True
        if not masks and (exact_gsec or not found or not TREE_GSEC_ALONE):
            # the Gomory-Hu tree's cuts (the tree's nodes, and the root with ROOT_GOMORY_HU), then the
            # exact separation by one flow per cluster pair where they find none (the root, and the
            # tree's nodes with TREE_EXACT_GSEC)
            sets = gsec_by_gomory_hu(model, x) if (ROOT_GOMORY_HU or not exact_gsec) else []
            examined = 0 if (exact_gsec or TREE_EXACT_GSEC) else self.npairs
            while not sets and examined < self.npairs and not self.out_of_time():
                budget = max(0.5, self.lp_seconds)
                rem = self.remaining()
                deadline = time.perf_counter() + (budget if rem is None else min(budget, rem))
                sets, done = model.separate_gsec(x, deadline=deadline, start=self.gsec_start)
                self.gsec_start += done
                examined += done
            if sets:
                self.add_rows("gsec", [model.gsec_row(ins, a, b) for ins, a, b in sets])
                found = True
        return found
