"""The LP of ``"highs-bc"`` on a sparse edge set: one warm-started HiGHS object, cuts kept as node sets,
reduced-cost pricing and fixing over the whole cost matrix; not a back-end itself.

Every cut is stored as a list of node sets ``S_1..S_k`` with a right-hand side ``b``: the row
:math:`\\sum_i x(E(S_i)) \\le b` (a subtour constraint is one set, a blossom or comb its handle and
teeth, :mod:`solvers.tours.combs`).  The coefficient of an edge is the number of sets holding both of its
ends, so a column added later (pricing) gets its coefficients in every row, and the reduced cost of
every edge of the matrix is one sparse product :math:`M^\\top \\operatorname{diag}(\\pi) M`.  In HiGHS a
large set enters its row as :math:`-x(\\delta(S))/2` instead, with :math:`|S|` on the right-hand side
(equal on the degree equations, and far sparser: :func:`row_forms`); :meth:`CutLP.duals` turns the
duals back to the set form, so pricing, fixing and the bound are computed as above.

References
----------
.. [1] Applegate, Bixby, Chvátal, Cook (2006), *The Traveling Salesman Problem: A Computational Study*,
   Princeton UP, ch. 12 (the LP over a core edge set, pricing, cut pool).
.. [2] Padberg, Rinaldi (1991), SIAM Review 33(1), 60–100 (reduced-cost fixing, cut pool).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from ._shared import configured_highs, run_lp


class SetCut:
    """A row :math:`\\sum_i w_i x(E(S_i)) \\le` ``rhs`` with ``family`` naming its separator; the weights
    ``w`` are 1 (``weights=None``: subtours, blossoms, combs) or, for a local cut
    (:mod:`solvers.tours.local_cuts`), any reals."""

    __slots__ = ("sets", "rhs", "family", "age", "key", "delta", "shift", "pinned", "weights")

    def __init__(self, sets, rhs, family, weights=None):
        self.sets = [np.asarray(s, dtype=np.int64) for s in sets]
        self.weights = np.ones(len(self.sets)) if weights is None else np.asarray(weights, dtype=float)
        self.rhs = float(rhs)
        self.family = family
        self.age = 0
        # the LP row's form, set when the cut becomes a row (:func:`row_forms`): per set, x(delta(S))
        # instead of x(E(S)); ``shift`` is what that moves the row's right-hand side by
        self.delta = np.zeros(len(self.sets), dtype=bool)
        self.shift = 0.0
        self.pinned = False  # a branching row of the tree: never purged
        self.key = (tuple(tuple(np.sort(s).tolist()) for s in self.sets), self.rhs)
        if weights is not None:
            self.key += (tuple(self.weights.tolist()),)

    @property
    def unit(self) -> bool:
        """Every set of weight 1 (the comb form that :func:`solvers.tours.tighten.tighten` takes)."""
        return bool(np.all(self.weights == 1.0))


def set_matrix(cuts, N):
    """``(M, owner)``: the sparse set-by-node membership matrix of ``cuts`` and each set's cut index
    (the sets' weights: :func:`set_weights`)."""
    sets = [s for cut in cuts for s in cut.sets]
    if not sets:
        return sp.csr_matrix((0, N)), np.zeros(0, dtype=np.int64)
    r = len(sets)
    rows = np.repeat(np.arange(r), [s.size for s in sets])
    cols = np.concatenate(sets)
    owner = np.repeat(np.arange(len(cuts)), [len(cut.sets) for cut in cuts])
    return sp.csr_matrix((np.ones(rows.size), (rows, cols)), shape=(r, N)), owner


def set_weights(cuts) -> np.ndarray:
    """The weight of every set of ``cuts``, in :func:`set_matrix`'s order."""
    return np.concatenate([c.weights for c in cuts]) if cuts else np.zeros(0)


def cut_coefficients(cuts, N, a, b):
    """Sparse ``len(cuts) x len(a)`` matrix: the coefficient of edge ``a[k]-b[k]`` in each cut."""
    M, owner = set_matrix(cuts, N)
    if M.shape[0] == 0 or len(a) == 0:
        return sp.csr_matrix((len(cuts), len(a)))
    both = M[:, a].multiply(M[:, b])  # set x edge: 1 when both ends are in the set
    return _per_cut(owner, both, cuts)


def _per_cut(owner, per_set, cuts):
    """The set-by-edge matrix ``per_set`` summed over the sets of each cut with their weights (``owner``:
    each set's cut)."""
    agg = sp.csr_matrix((set_weights(cuts), (owner, np.arange(owner.size))), shape=(len(cuts), owner.size))
    return (agg @ per_set).tocsr()


def _ends(cuts, N, a, b):
    """``(owner, both, cross)``: each set's cut (:func:`set_matrix`) and, per set and edge ``a[k]-b[k]``,
    whether both ends lie in the set and whether exactly one does (sparse 0/1 matrices)."""
    M, owner = set_matrix(cuts, N)
    Mu, Mv = M[:, a], M[:, b]
    both = Mu.multiply(Mv)
    cross = (Mu + Mv - 2 * both).tocsr()
    cross.eliminate_zeros()
    return owner, both.tocsr(), cross


def row_forms(cuts, N, a, b) -> None:
    """Choose each set's form in the LP row of its cut (``cut.delta``, ``cut.shift``): with the degree
    equations, :math:`x(E(S)) = |S| - x(\delta(S))/2`, so a set may enter its row as
    :math:`-x(\delta(S))/2` with ``|S|`` moved to the right-hand side.  The form with fewer nonzeros
    over the edges ``a-b`` is taken: a large set has many edges inside and few crossing (Concorde
    keeps every cut in the crossing form).  The LP is the same; its rows are sparser."""
    if not cuts or len(a) == 0:
        return
    _, both, cross = _ends(cuts, N, a, b)
    flags = np.diff(cross.indptr) < np.diff(both.indptr)
    sizes = np.array([s.size for c in cuts for s in c.sets], dtype=float) * set_weights(cuts)
    start = 0
    for c in cuts:
        k = len(c.sets)
        c.delta = flags[start: start + k].copy()
        c.shift = float(sizes[start: start + k][c.delta].sum())
        start += k


def lp_coefficients(cuts, N, a, b):
    """Sparse ``len(cuts) x len(a)``: the LP rows of ``cuts`` over the edges ``a-b`` in their chosen forms
    (:func:`row_forms`): +1 per set holding both ends, -1/2 per crossing-form set holding one."""
    if not cuts or len(a) == 0:
        return sp.csr_matrix((len(cuts), len(a)))
    owner, both, cross = _ends(cuts, N, a, b)
    flags = np.concatenate([c.delta for c in cuts]).astype(float)
    out = _per_cut(owner, sp.diags(1.0 - flags) @ both + sp.diags(-0.5 * flags) @ cross, cuts)
    out.eliminate_zeros()
    return out


class CutLP:
    """The LP relaxation over a growing set of edges ``u < v`` of the ``N x N`` cost matrix ``C``
    (``inf``: no edge); ``fixed`` pairs have lower bound 1."""

    def __init__(self, C, pairs, fixed_pairs, threads, seed, options):
        import highspy

        self.hs = highspy
        self.C = C
        self.N = N = C.shape[0]
        self.h = configured_highs(threads, seed, options, method="highs-bc")
        self.col = np.full((N, N), -1, dtype=np.int64)
        self.u = np.zeros(0, dtype=np.int64)
        self.v = np.zeros(0, dtype=np.int64)
        self.cost = np.zeros(0)
        self.cuts: list[SetCut] = []  # rows after the N degree rows, in order
        self.pool: dict = {}  # key -> SetCut, every cut ever added (the LP's rows and the removed ones)
        self.fixed_pairs = [tuple(sorted(map(int, e))) for e in fixed_pairs]
        self.retries = 0  # LPs solved again from scratch (run)
        inf = highspy.kHighsInf
        self.h.addRows(N, np.full(N, 2.0), np.full(N, 2.0), 0, np.zeros(0, np.int32), np.zeros(0, np.int32),
                       np.zeros(0))
        self.inf = inf
        self._pc = None  # (cuts, set matrix, owner, weights, rhs) of the pool, in its order (_pool_activity)
        self.add_edges(np.asarray(list(pairs) + self.fixed_pairs, dtype=np.int64).reshape(-1, 2))

    # ------------------------------------------------------------------ columns
    def add_edges(self, pairs) -> int:
        """Add the edges of ``pairs`` not yet in the LP (with their coefficients in every row)."""
        pairs = np.asarray(pairs, dtype=np.int64).reshape(-1, 2)
        if not pairs.size:
            return 0
        a, b = np.minimum(pairs[:, 0], pairs[:, 1]), np.maximum(pairs[:, 0], pairs[:, 1])
        ok = (a != b) & np.isfinite(self.C[a, b])
        a, b = a[ok], b[ok]
        key = np.unique(a * self.N + b)
        a, b = key // self.N, key % self.N
        new = self.col[a, b] < 0
        a, b = a[new], b[new]
        k = a.size
        if not k:
            return 0
        start = self.u.size
        self.col[a, b] = self.col[b, a] = start + np.arange(k)
        self.u, self.v = np.concatenate([self.u, a]), np.concatenate([self.v, b])
        c = self.C[a, b]
        self.cost = np.concatenate([self.cost, c])
        fixed = {e for e in self.fixed_pairs}
        lo = np.array([1.0 if (int(p), int(q)) in fixed else 0.0 for p, q in zip(a, b)])
        deg = sp.csr_matrix((np.ones(2 * k), (np.concatenate([a, b]), np.tile(np.arange(k), 2))), shape=(self.N, k))
        A = sp.vstack([deg, lp_coefficients(self.cuts, self.N, a, b)]).tocsc()
        self.h.addCols(k, c, lo, np.ones(k), A.nnz, A.indptr[:-1].astype(np.int32), A.indices.astype(np.int32),
                       A.data.astype(float))
        return k

    # ------------------------------------------------------------------ rows
    def add_cuts(self, cuts) -> int:
        """Add the cuts not already rows of the LP; returns how many were added."""
        have = {c.key for c in self.cuts}
        new = []
        for c in cuts:
            if c.key in have:
                continue
            have.add(c.key)
            old = self.pool.get(c.key)
            if old is not None:
                c = old
                c.age = 0
            self.pool[c.key] = c
            new.append(c)
        if not new:
            return 0
        row_forms(new, self.N, self.u, self.v)
        A = lp_coefficients(new, self.N, self.u, self.v)
        self.h.addRows(len(new), np.full(len(new), -self.inf), np.array([c.rhs - c.shift for c in new]), A.nnz,
                       A.indptr[:-1].astype(np.int32), A.indices.astype(np.int32), A.data.astype(float))
        self.cuts += new
        return len(new)

    def purge(self, max_age: int = 3) -> int:
        """Remove the rows slack at the last solve for more than ``max_age`` solves (they stay in the pool)."""
        if not self.cuts:
            return 0
        sol = self.h.getSolution()
        act = np.asarray(sol.row_value)[self.N:]
        dual = np.asarray(sol.row_dual)[self.N:]
        rhs = np.array([c.rhs - c.shift for c in self.cuts])  # the rows' own right-hand sides
        slack = (rhs - act > 1e-6) & (np.abs(dual) < 1e-9)
        for c, s in zip(self.cuts, slack):
            c.age = c.age + 1 if s and not c.pinned else 0
        drop = np.flatnonzero(np.array([c.age > max_age for c in self.cuts]))
        if drop.size:
            self.h.deleteRows(drop.size, (self.N + drop).astype(np.int32))
            keep = np.ones(len(self.cuts), dtype=bool)
            keep[drop] = False
            self.cuts = [c for c, k in zip(self.cuts, keep) if k]
        return int(drop.size)

    def _pool_activity(self, x):
        """``(cuts, lhs - rhs)`` of every cut of the pool at ``x``, summed over the support of ``x`` only: the
        pool's set-by-node matrix is kept (extended as cuts come), not a cut-by-column one, whose size is the
        sets' sizes times the columns at their nodes (a dsj1000 run held 15.6 GB in building it)."""
        allc = list(self.pool.values())
        if self._pc is None or self._pc[0] < len(allc):
            start = 0 if self._pc is None else self._pc[0]
            new = allc[start:]
            M, owner = set_matrix(new, self.N)
            parts = (M.tocsc(), owner + start, set_weights(new), np.array([c.rhs for c in new], dtype=float))
            if self._pc is not None:
                old = self._pc[1:]
                parts = (sp.vstack([old[0], parts[0]]).tocsc(), *(np.concatenate([o, q]) for o, q in
                                                                   zip(old[1:], parts[1:])))
            self._pc = (len(allc), *parts)
        _, M, owner, w, rhs = self._pc
        sup = np.flatnonzero(x)
        per_set = M[:, self.u[sup]].multiply(M[:, self.v[sup]]) @ x[sup]  # x(E(S)) of every set
        return allc, np.bincount(owner, weights=w * per_set, minlength=len(allc)) - rhs

    def violated_in_pool(self, x, tol=1e-6, limit=200):
        """Cuts of the pool that are not LP rows and are violated at ``x``."""
        if len(self.pool) == len(self.cuts):
            return []
        allc, viol = self._pool_activity(x)
        rows = {c.key for c in self.cuts}
        order = np.argsort(-viol)
        out = []
        for i in order[:limit + len(rows)].tolist():
            if viol[i] <= tol or len(out) >= limit:
                break
            if allc[i].key not in rows:
                out.append(allc[i])
        return out

    def nearly_tight(self, x, slack=0.2, limit=50):
        """The cuts of the pool (rows or not) with a slack below ``slack`` at ``x``, tightest first."""
        if not self.pool:
            return []
        allc, viol = self._pool_activity(x)
        idx = np.flatnonzero(viol > -slack)
        idx = idx[np.argsort(-viol[idx], kind="stable")][:limit]
        return [allc[i] for i in idx.tolist()]

    # ------------------------------------------------------------------ solving
    def run(self, seconds_left) -> bool:
        """Solve (warm start); ``False`` when no time is left.  HiGHS's LP time limit counts the object's
        total run time, hence the offset.  A failed or infeasible solve is repeated once from scratch
        (:func:`~solvers.backends._shared.run_lp`); :meth:`status` then reports what the second solve gave,
        and ``self.retries`` counts the repeats."""
        if seconds_left is not None:
            if seconds_left <= 0:
                return False
            self.h.setOptionValue("time_limit", float(self.h.getRunTime() + seconds_left))
        self.retries += run_lp(self.h)
        return True

    def status(self) -> str:
        MS = self.hs.HighsModelStatus
        st = self.h.getModelStatus()
        if st == MS.kOptimal:
            return "optimal"
        if st == MS.kInfeasible:
            return "infeasible"
        if st in (MS.kTimeLimit, MS.kInterrupt):
            return "time"
        return self.h.modelStatusToString(st)

    def x(self):
        return np.asarray(self.h.getSolution().col_value)

    def objective(self) -> float:
        return float(self.h.getInfo().objective_function_value)

    def duals(self):
        """``(y, pi)``: degree-row and cut-row duals of the rows in the E(S) form (:class:`SetCut`).  A
        row holding a set in the crossing form is the E(S) row minus half the degree rows of the set's
        nodes (:func:`row_forms`): its dual is the same, and each of those nodes' degree dual is
        moved by half of it, which is undone here."""
        d = np.asarray(self.h.getSolution().row_dual)
        y, pi = d[: self.N].copy(), np.minimum(d[self.N:], 0.0)  # a <= row's multiplier is <= 0
        if self.cuts and any(c.delta.any() for c in self.cuts):  # weighted sets may shift by 0 in all
            M, owner = set_matrix(self.cuts, self.N)
            flags = np.concatenate([c.delta for c in self.cuts])
            w = np.where(flags, pi[owner] * set_weights(self.cuts), 0.0)
            y -= 0.5 * (M.T @ w)
        return y, pi

    def full_reduced_costs(self):
        """The ``N x N`` reduced costs of every edge of ``C`` at the current duals (``inf`` for no edge)."""
        y, pi = self.duals()
        R = self.C - y[:, None] - y[None, :]
        Mw, w = self._dual_sets(pi)
        if w.size:
            B = (Mw.T @ sp.diags(w) @ Mw).toarray()
            np.fill_diagonal(B, 0.0)
            R = R - B
        np.fill_diagonal(R, np.inf)
        return R

    def _dual_sets(self, pi):
        """``(M, w)``: the set-by-node matrix of the cuts' sets whose multiplier (dual times set weight)
        ``w`` is nonzero, and those multipliers (empty when none is)."""
        if not self.cuts or not np.any(pi != 0):
            return None, np.zeros(0)
        M, owner = set_matrix(self.cuts, self.N)
        w = pi[owner] * set_weights(self.cuts)
        nz = np.flatnonzero(w != 0)
        return M[nz], w[nz]

    def lagrangian_bound(self, R=None) -> float:
        """A lower bound valid over *all* edges: the Lagrangian dual at the current multipliers (valid for
        any degree multipliers and cut multipliers <= 0, optimal LP or not), every edge at its best
        bound (``x_e = 1`` when its reduced cost is negative)."""
        if R is None:
            R = self.full_reduced_costs()
        y, pi = self.duals()
        rhs = np.array([c.rhs for c in self.cuts])
        iu = np.triu_indices(self.N, 1)
        r = R[iu]
        r = r[np.isfinite(r)]
        fixed_term = 0.0
        for a, b in self.fixed_pairs:  # lower bound 1: the edge's reduced cost counts in full
            fixed_term += max(0.0, float(R[a, b]))
        return float(2.0 * y.sum() + (pi @ rhs if rhs.size else 0.0) + r[r < 0].sum() + fixed_term)

    def column_bound(self, lo, hi, R=None) -> float:
        """A lower bound over the LP's columns with bounds ``lo <= x <= hi`` (every other edge at 0): the
        Lagrangian dual at the current multipliers, each column at the bound its reduced cost prefers.
        Unlike the LP's objective it holds whether or not HiGHS's solution is optimal to the last
        digit (a simplex point within its dual tolerances can overstate the minimum), so the tree prunes
        and bounds with it."""
        y, pi = self.duals()
        r = self.column_reduced_costs((y, pi)) if R is None else R[self.u, self.v]
        rhs = np.array([c.rhs for c in self.cuts])
        return float(2.0 * y.sum() + (pi @ rhs if rhs.size else 0.0) + np.where(r > 0, r * lo, r * hi).sum())

    def column_reduced_costs(self, duals=None) -> np.ndarray:
        """The reduced costs of the LP's columns only (:meth:`full_reduced_costs` restricted to them, without
        the ``N x N`` matrix): what :meth:`column_bound` needs at every tree node.  ``duals``: the ``(y, pi)``
        of :meth:`duals` when the caller has them already."""
        y, pi = self.duals() if duals is None else duals
        r = self.cost - y[self.u] - y[self.v]
        Mw, w = self._dual_sets(pi)
        if w.size:
            Mw = Mw.tocsc()
            both = Mw[:, self.u].multiply(Mw[:, self.v])  # set s holds both ends of column e
            r = r - np.asarray(both.T @ w).ravel()
        return r

    def price(self, R=None, per_node: int = 10, tol: float = 1e-7) -> int:
        """Add edges of negative reduced cost (at most ``per_node`` per node, the most negative)."""
        if R is None:
            R = self.full_reduced_costs()
        neg = R < -tol
        neg[self.u, self.v] = neg[self.v, self.u] = False
        if not neg.any():
            return 0
        k = min(per_node, self.N - 1)
        idx = np.argpartition(R, k, axis=1)[:, :k]
        rows = np.repeat(np.arange(self.N), k)
        cols = idx.ravel()
        ok = neg[rows, cols]
        return self.add_edges(np.column_stack([rows[ok], cols[ok]]))

    def fix_out(self, cols) -> None:
        """Bound the LP columns ``cols`` at 0 (reduced-cost fixing)."""
        cols = np.asarray(cols, dtype=np.int32)
        if cols.size:
            self.h.changeColsBounds(cols.size, cols, np.zeros(cols.size), np.zeros(cols.size))

    def set_row_bounds(self, cut, lo: float, hi: float) -> None:
        """Bounds ``lo <= x(E(S_1)) + ... <= hi`` on the row of ``cut`` (a row of the LP), in the set form
        (moved by the row's ``shift`` for HiGHS)."""
        k = next(i for i, c in enumerate(self.cuts) if c is cut)
        self.h.changeRowBounds(self.N + k, lo - cut.shift if np.isfinite(lo) else -self.inf,
                               hi - cut.shift if np.isfinite(hi) else self.inf)

    def family_counts(self) -> dict:
        out: dict = {}
        for c in self.pool.values():
            out[c.family] = out.get(c.family, 0) + 1
        return out
