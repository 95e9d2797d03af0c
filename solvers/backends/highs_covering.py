r"""``"highs-cover"``: exact covering tours by branch-and-cut on HiGHS.

The model (:class:`~solvers.backends._covering_cuts.CoveringCutModel`) is the node–edge formulation of
the generalised TSP (Fischetti, Salazar & Toth 1997) with *covering* group rows: ``y_v`` = node ``v`` is
visited, ``x_e`` = edge ``e`` is used,

.. math::

    \min \sum_e d_e x_e \quad\text{s.t.}\quad
    \sum_{v \in G_k} y_v \ge 1 \;(\text{every group}),\qquad
    x(\delta(v)) = 2 y_v \;(\text{every node}),\qquad y_r = 1 \;(\text{the depot}),

    x(\delta(S)) \ge 2\,(y_i + y_j - 1) \;(i \in S,\ j \notin S),\qquad x, y \in \{0, 1\},

where the last family (the generalised subtour cuts, strengthened to :math:`2 y_i` or 2 when a group
or the depot lies on one side) is separated exactly by the Gomory–Hu tree of the support graph.  Two
more families tighten the root: :math:`x_e \le y_v` for both ends of an edge, and
:math:`x(\delta(S)) \ge 2` for ``S`` holding the depot (else one of the smallest groups) and missing
another group, by one maximum flow per group.  With ``x_e <= 1`` every integer point visits at least 3
nodes, so the tours of 1 and 2 nodes are enumerated first (vectorised over all nodes and pairs) and the
MILP searches the longer ones.

Steps:

0. the nodes of no group through which the triangle inequality holds are left out (a tour never needs
   them; :func:`shortcut_nodes`);
1. the best tour of at most 2 nodes (length 0 ends the search: distances are non-negative);
2. an incumbent from the covering heuristic shared with ``"cover-local"`` (greedy covering, then node
   drops, node swaps, 2-opt and Or-opt), improved during the root by LP-guided tours (the nodes with
   ``y >= 1/2``, completed greedily);
3. the root, cut and price: the LP on a working set of edges (every node's 10 nearest neighbours and
   the incumbent's edges; :class:`~solvers.backends._covering_cuts.CoveringLP`), cuts added and slack
   ones purged in rounds, absent edges priced from the row duals and added when their reduced cost is
   negative, until no cut is violated and no edge prices out (or the bound stalls); the restricted
   LP's value plus the absent edges' negative reduced costs is a valid bound in every round;
4. the integer phase: reduced-cost fixing against the incumbent decides which absent edges can still
   matter (they become columns) and bounds the others at 0; HiGHS's MIP runs on the model with the
   root cuts and the cutoff ``objective_bound`` (a tour must beat the incumbent), re-solved with the
   cuts of every integer point made of several cycles until its optimum is one tour or nothing beats
   the incumbent (HiGHS 1.16 has no lazy-constraint callback, so the loop re-solves).  A point with
   subtours is also repaired into a tour (its cycles joined, then the local search).

A time limit gives ``FEASIBLE`` with the best tour and the proven bound (the minimum of the small
tours' optimum and the MIP dual bound), or ``NO_SOLUTION``; the call returns within
``time_limit * 1.1 + 1`` s.  Symmetric matrices only: an asymmetric one is refused (``accepts``).

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Oper. Res. 45(3):378–394, 1997.  M. Gendreau, G. Laporte,
F. Semet, "The covering tour problem", Oper. Res. 45(4):568–576, 1997.  G. Dudek, K. Romanik,
S. Whitesides, "Localizing a robot with minimum travel", SIAM J. Comput. 27(2), 1998, Def. 2.1.
"""

from __future__ import annotations

import logging
import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import CoveringTourProblem
from ..registry import Backend
from ..result import Result, Status
from ._covering_cuts import CoveringCutModel, CoveringLP, edge_index, nearest_neighbour_edges
from ._covering_search import greedy_covering_tour, improve_covering_tour
from ._shared import configured_highs

_log = logging.getLogger(__name__)

__all__ = ["solve_covering_tour", "best_small_tour", "shortcut_nodes", "symmetric_only", "STATUS_TABLE", "OPTIONS"]


def symmetric_only(cp) -> str | None:
    """The refusal of ``"highs-cover"``: ``None`` for a symmetric distance matrix."""
    return None if cp.is_symmetric else "takes symmetric distance matrices only (the model has one column per edge)"


BACKENDS = [
    Backend("highs-cover", CoveringTourProblem, "solvers.backends.highs_covering:solve_covering_tour",
            ("highspy",), "highs", "exact",
            "covering tour (a node of every group) by branch-and-cut on HiGHS with Gomory-Hu cut separation",
            accepts=symmetric_only),
]

#: HiGHS's MIP status (``HighsModelStatus`` member name) → what the integer loop concludes:
#: a Status, ``"incumbent"`` (nothing beats the incumbent: it is optimal) or ``"limit"`` (FEASIBLE
#: with the bound so far when a tour is known, else NO_SOLUTION)
STATUS_TABLE = {
    "kOptimal": Status.OPTIMAL,
    "kInfeasible": "incumbent",
    "kObjectiveBound": "incumbent",
    "kTimeLimit": "limit",
    "kIterationLimit": "limit",
    "kSolutionLimit": "limit",
    "kInterrupt": "limit",
    "kHighsInterrupt": "limit",
    "kMemoryLimit": "limit",
    "kObjectiveTarget": "limit",
    "kUnbounded": Status.ERROR,
    "kUnboundedOrInfeasible": "incumbent",
    "kNotset": Status.ERROR,
    "kLoadError": Status.ERROR,
    "kModelError": Status.ERROR,
    "kPresolveError": Status.ERROR,
    "kSolveError": Status.ERROR,
    "kPostsolveError": Status.ERROR,
    "kModelEmpty": Status.ERROR,
    "kUnknown": Status.ERROR,
}

#: the options ``"highs-cover"`` accepts besides time_limit, seed and threads (checked by solve())
OPTIONS = ("verbose", "max_root_rounds", "root_stall_rounds", "initial_tour", "highs_options")


def best_small_tour(cp: CoveringTourProblem, M: np.ndarray | None = None) -> tuple[float, list[int]] | None:
    """The shortest feasible tour of 1 or 2 nodes, ``(length, order)``, or ``None`` when every
    feasible tour needs 3 nodes or more (every node pair is checked, in blocks of rows).

    Examples
    --------
    >>> cp = CoveringTourProblem([[0, 2, 5], [2, 0, 1], [5, 1, 0]], groups=[[1], [2]])
    >>> best_small_tour(cp)
    (2.0, [1, 2])
    """
    M = cp.membership() if M is None else M
    m = M.shape[1]
    count = M.sum(axis=1)
    d = cp.distances
    if cp.depot is not None:
        r = cp.depot
        if count[r] == m:
            return 0.0, [r]
        ok = (M | M[r]).all(axis=1)
        ok[r] = False
        if not ok.any():
            return None
        loop = d[r] + d[:, r]
        v = int(np.flatnonzero(ok)[np.argmin(loop[ok])])
        return float(loop[v]), [r, v]
    full = np.flatnonzero(count == m)
    if full.size:
        return 0.0, [int(full[0])]
    Mf = M.astype(np.float32)
    best = None
    block = max(1, 2_000_000 // max(1, cp.n))
    for a in range(0, cp.n, block):
        rows = np.arange(a, min(cp.n, a + block))
        cover = count[rows, None] + count[None, :] - (Mf[rows] @ Mf.T) >= m - 0.5
        cover[np.arange(rows.size), rows] = False
        if not cover.any():
            continue
        loop = np.where(cover, d[rows] + d[:, rows].T, np.inf)
        k = int(np.argmin(loop))
        i, j = divmod(k, cp.n)
        if best is None or loop.flat[k] < best[0]:
            best = (float(loop.flat[k]), [int(rows[i]), int(j)])
    return best


def shortcut_nodes(cp: CoveringTourProblem, max_work: float = 4e8) -> np.ndarray:
    """The nodes in no group (and not the depot) that a shortest tour never needs: the triangle
    inequality through each of them holds for every pair, :math:`d_{ab} \le d_{au} + d_{ub}`, so
    shortcutting it never lengthens a tour.  Checked only while ``|candidates| * n^2 <= max_work``.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(4.0), np.arange(4.0)))
    >>> shortcut_nodes(CoveringTourProblem(d, groups=[[0], [3]])).tolist()
    [1, 2]
    """
    M = cp.membership()
    idle = ~M.any(axis=1)
    if cp.depot is not None:
        idle[cp.depot] = False
    cand = np.flatnonzero(idle)
    if not cand.size or cand.size * cp.n * cp.n > max_work:
        return cand[:0]
    d = cp.distances
    tol = 1e-9 * max(1.0, float(d.max()))
    return np.array([u for u in cand if (d <= d[:, u, None] + d[None, u, :] + tol).all()], dtype=np.int64)


def solve_covering_tour(cp: CoveringTourProblem, *, time_limit=None, seed=None, threads=None, inner=None,
                        verbose: bool = False, max_root_rounds: int = 200, root_stall_rounds: int = 10,
                        initial_tour=None, highs_options: dict | None = None) -> Result:
    """Solve a symmetric covering tour problem exactly by branch-and-cut on HiGHS.

    Parameters
    ----------
    cp : CoveringTourProblem
        A problem with a symmetric distance matrix.
    time_limit, seed, threads
        Seconds for the whole call (a limit that is hit gives ``FEASIBLE`` with the best tour and
        the proven bound), the seed of the heuristic and of HiGHS, HiGHS's thread count.
    verbose : bool
        Show HiGHS's log.
    max_root_rounds, root_stall_rounds : int
        The root cut loop stops after ``max_root_rounds`` LP solves, or when the bound has not risen
        (relatively, by 1e-6) over the last ``root_stall_rounds``.
    initial_tour : sequence of int, optional
        A feasible node order that becomes the first incumbent when it beats the heuristic's.
    highs_options : dict, optional
        HiGHS options set verbatim (``{"mip_heuristic_effort": 0.2}``, ...); one HiGHS does not know
        is a TypeError naming it.

    Returns
    -------
    Result
        ``OPTIMAL`` with ``bound == objective`` when proved; the raw solution is the node order.

    Raises
    ------
    TypeError
        An unknown option (raised by :func:`solvers.solve`, which checks the options against this
        signature and lists the accepted ones), or a HiGHS option HiGHS does not know.
    UnsupportedForm
        An asymmetric distance matrix, or an inner solver named.

    Examples
    --------
    >>> from solvers import solve
    >>> p = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [2, 1.5]])
    >>> d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    >>> cp = CoveringTourProblem(d, groups=[[1, 2], [2, 3], [1, 3]], depot=0)
    >>> r = solve(cp, "highs-cover")
    >>> r.status.name, round(r.objective, 6), len(r.solution)      # e.g. 0 -> 1 -> 2 -> 0: 4 + 3 + 5
    ('OPTIMAL', 12.0, 3)
    """
    if inner is not None:
        raise UnsupportedForm(f"back-end 'highs-cover' has no inner solvers, got {inner!r}")
    reason = symmetric_only(cp)
    if reason is not None:
        raise UnsupportedForm(f"back-end 'highs-cover' {reason}")
    t_start = time.perf_counter()
    removable = shortcut_nodes(cp)
    if removable.size:
        keep = np.setdiff1d(np.arange(cp.n), removable)
        new_index = np.full(cp.n, -1)
        new_index[keep] = np.arange(keep.size)
        sub = CoveringTourProblem(cp.distances[np.ix_(keep, keep)], [new_index[g] for g in cp.groups],
                                  None if cp.depot is None else int(new_index[cp.depot]))
        start = None
        if initial_tour is not None:
            problems = cp.violations(initial_tour)
            if problems:
                raise ValueError("initial_tour: " + "; ".join(problems))
            start = [int(new_index[v]) for v in initial_tour if new_index[v] >= 0]
        res = solve_covering_tour(sub, time_limit=time_limit, seed=seed, threads=threads, verbose=verbose,
                                  max_root_rounds=max_root_rounds, root_stall_rounds=root_stall_rounds,
                                  initial_tour=start, highs_options=highs_options)
        if res.solution is not None:
            res.solution = [int(keep[v]) for v in res.solution]
        res.message = (f"{res.message}; {removable.size} nodes of no group left out (the triangle inequality "
                       "through them holds: a tour never needs them)")
        res.metrics["nodes_left_out"] = int(removable.size)
        return res
    deadline = None if time_limit is None else t_start + float(time_limit)
    M = cp.membership()
    small = best_small_tour(cp, M)
    if small is not None and small[0] <= 0.0:
        return Result(Status.OPTIMAL, objective=0.0, bound=0.0, solution=small[1], termination="optimal",
                      message="highs-cover: a tour of length 0 covers every group")
    if cp.n < 3:
        return Result(Status.OPTIMAL, objective=small[0], bound=small[0], solution=small[1], termination="optimal",
                      message="highs-cover: enumerated (n <= 2)")
    search = _CoverSearch(cp, M, deadline, seed, threads, verbose, highs_options)
    search.offer(greedy_covering_tour(cp.distances, M, cp.depot))
    if small is not None:
        search.offer(small[1])
    if initial_tour is not None:
        problems = cp.violations(initial_tour)
        if problems:
            raise ValueError("initial_tour: " + "; ".join(problems))
        search.offer(list(initial_tour))
    return search.run(small[0] if small is not None else np.inf, max_root_rounds, root_stall_rounds)


class _CoverSearch:
    """The state of one branch-and-cut run: the incumbent, the HiGHS model (:class:`CoveringLP`), the
    cut counts and the timings."""

    def __init__(self, cp, M, deadline, seed, threads, verbose, highs_options, core_neighbours=10):
        self.cp, self.M, self.deadline = cp, M, deadline
        self.time_limit = None if deadline is None else deadline - time.perf_counter()
        self.model = CoveringCutModel(cp)
        self.d = cp.distances
        self.best_tour: list[int] | None = None
        self.ub = np.inf
        data = self.model.d[self.model.i, self.model.j]
        # with integer distances every tour length is an integer: a bound above ub - 1 proves ub
        self.step = 1.0 if np.array_equal(data, np.round(data)) else 0.0
        self.counts: dict[str, int] = {}
        self.metrics: dict = {}
        self.timing: dict[str, float] = {}  # seconds per stage
        self.t_start = time.perf_counter()
        self.highs_args = (threads, seed, highs_options, verbose)
        self.core_neighbours = core_neighbours
        self.lp: CoveringLP | None = None
        self.gh_threshold = 10  # the Gomory-Hu separation runs when the cheap families find fewer cuts

    # -- helpers ------------------------------------------------------------------------------------

    def remaining(self):
        return None if self.deadline is None else self.deadline - time.perf_counter()

    def out_of_time(self) -> bool:
        return self.deadline is not None and time.perf_counter() >= self.deadline

    def offer(self, order) -> None:
        """Polish a feasible order by the local search and keep it when it beats the incumbent."""
        order = improve_covering_tour(self.d, self.M, self.cp.depot, order, self.deadline)
        if not self.cp.violations(order):
            length = self.cp.length(order)
            if length < self.ub - 1e-12:
                self.ub, self.best_tour = length, [int(v) for v in order]

    def proves(self, lb: float) -> bool:
        tol = 1e-6 * max(1.0, abs(self.ub))
        return lb > self.ub - self.step + tol if self.step else lb >= self.ub - tol

    def build(self) -> None:
        """The HiGHS model on the core edges: every node's nearest neighbours and the incumbent's edges."""
        threads, seed, highs_options, verbose = self.highs_args
        h = configured_highs(threads, seed, highs_options, verbose=verbose, method="highs-cover")
        n = self.cp.n
        core = [nearest_neighbour_edges(self.d, self.core_neighbours)]
        if self.best_tour is not None and len(self.best_tour) > 2:
            t = np.asarray(self.best_tour)
            u = np.roll(t, -1)
            core.append(edge_index(n, np.minimum(t, u), np.maximum(t, u)))
        self.lp = CoveringLP(self.model, h, np.unique(np.concatenate(core)))
        deadline = self.deadline
        if deadline is not None:
            # HiGHS's own time limit is checked coarsely in parts of the MIP (a 200-node run overran a
            # 120 s limit by 22 s on a loaded machine): interrupt it from its callbacks as well
            def on_interrupt(event):
                if time.perf_counter() > deadline:
                    event.data_in.user_interrupt = True

            h.cbMipInterrupt.subscribe(on_interrupt)
            h.cbSimplexInterrupt.subscribe(on_interrupt)

    def add_cuts(self, cuts, kind: str) -> None:
        """Add :class:`Cut` objects, or (``kind == "link"``) rows on present columns."""
        if not cuts:
            return
        if kind == "link":
            self.lp.add_rows(cuts, [None] * len(cuts))
        else:
            rows = [self.model.cut_row(c) for c in cuts]
            self.lp.add_rows(rows, [self.model.row_side(c) for c in cuts])
        self.counts[kind] = self.counts.get(kind, 0) + len(cuts)

    @property
    def cuts(self) -> int:
        return sum(self.counts.values())

    def cuts_message(self) -> str:
        return ", ".join(f"{v} {k}" for k, v in self.counts.items() if v) or "no"

    def run_highs(self) -> None:
        h = self.lp.h
        if self.deadline is not None:  # a margin: HiGHS's MIP presolve checks its clock coarsely
            h.setOptionValue("time_limit", float(h.getRunTime() + max(0.8 * self.remaining(), 1e-3)))
        t0 = time.perf_counter()
        h.run()
        self.timing["highs"] = self.timing.get("highs", 0.0) + time.perf_counter() - t0

    def result(self, status, bound, message, termination) -> Result:
        lp = self.lp
        if lp is not None:
            self.metrics.update(edges_used=lp.num_active_edges, edges=self.model.L,
                                fixed_columns=int(lp.fixed.sum()), purged_cuts=lp.purged)
        self.metrics.update(cuts=self.cuts, seconds=time.perf_counter() - self.t_start,
                            **{f"{k}_seconds": round(v, 3) for k, v in self.timing.items()})
        if self.best_tour is None:
            return Result(Status.NO_SOLUTION, bound=bound, message=message, termination=termination,
                          metrics=dict(self.metrics))
        if status is Status.OPTIMAL:
            bound = self.ub
        return Result(status, objective=self.ub, bound=bound, solution=list(self.best_tour), message=message,
                      termination=termination, metrics=dict(self.metrics))

    # -- the search -----------------------------------------------------------------------------------

    def price(self, lb: float, max_new: int) -> tuple[float, np.ndarray, bool]:
        """Reduced costs at the LP optimum ``lb``: ``(valid bound, reduced costs, columns added)``; the
        absent edges with the most negative reduced costs (at most ``max_new``) become columns."""
        rc = self.lp.reduced_costs()
        absent = ~self.lp.active[: self.model.L]
        neg = np.flatnonzero(absent & (rc[: self.model.L] < -1e-9))
        valid = lb + float(np.minimum(rc[: self.model.L][absent], 0.0).sum())
        if neg.size:
            self.lp.add_edges(neg[np.argsort(rc[neg])[:max_new]])
        return valid, rc, bool(neg.size)

    def root(self, small_length: float, max_root_rounds: int, root_stall_rounds: int):
        """The root cut-and-price loop; returns ``(lb3, rc, valid, result or None)``: the best valid bound
        of the tours of 3 or more nodes, the last reduced costs and the valid bound of that last LP
        (for fixing), and a result when the root already decides (proof or time limit)."""
        import highspy

        model, h = self.model, self.lp.h
        M = highspy.HighsModelStatus
        history: list[float] = []
        lb3, rc, valid = 0.0, None, None
        h.setOptionValue("presolve", "off")
        h.setOptionValue("solver", "simplex")  # warm starts from the last basis after rows and columns
        for _ in range(max_root_rounds):
            if self.out_of_time():
                return lb3, None, None, self.result(
                    Status.FEASIBLE, min(small_length, lb3, self.ub), f"highs-cover: time limit in the root "
                    f"({len(history)} LP rounds, {self.cuts_message()} cuts)", "time_limit")
            self.run_highs()
            if h.getModelStatus() != M.kOptimal:
                rc = None
                break
            values = self.lp.values()
            lb = float(h.getInfo().objective_function_value)
            history.append(lb)
            t_price = time.perf_counter()
            valid, rc, priced = self.price(lb, max_new=max(50, self.cp.n))
            self.timing["pricing"] = self.timing.get("pricing", 0.0) + time.perf_counter() - t_price
            lb3 = max(lb3, valid)
            self.metrics.update(root_rounds=len(history), root_bound=min(small_length, lb3))
            _log.debug("root round %d: LP %.6g, bound %.6g, incumbent %.6g, %d rows, %d edges, %d simplex "
                       "iterations, %.2f s", len(history), lb, lb3, self.ub, h.getNumRow(),
                       self.lp.num_active_edges, h.getInfo().simplex_iteration_count, time.perf_counter() - self.t_start)
            if self.proves(min(small_length, lb3)):
                return lb3, None, None, self.result(
                    Status.OPTIMAL, self.ub, f"highs-cover: the root bound proves the tour optimal "
                    f"({len(history)} LP rounds, {self.cuts_message()} cuts)", "optimal")
            if len(history) % 3 == 1:
                self.lp_guided(values)
            if not priced and len(history) > root_stall_rounds and \
                    history[-1] - history[-1 - root_stall_rounds] <= 1e-6 * max(1.0, abs(history[-1])):
                break
            t_sep = time.perf_counter()
            links = model.violated_links(values)
            self.add_cuts(links, "link")
            groups = model.group_flow_cuts(values)
            self.add_cuts(groups, "group")
            t_gh = time.perf_counter()
            # the exact (Gomory-Hu) separation costs one maximum flow per support node: only when
            # the cheap families found little
            subtours = model.separate(values) if len(links) + len(groups) < self.gh_threshold else []
            self.add_cuts(subtours, "subtour")
            self.timing["links+groups"] = self.timing.get("links+groups", 0.0) + t_gh - t_sep
            self.timing["gomory-hu"] = self.timing.get("gomory-hu", 0.0) + time.perf_counter() - t_gh
            if not (links or groups or subtours or priced):
                break
            self.lp.purge()
        self.metrics["root_seconds"] = time.perf_counter() - self.t_start
        return lb3, rc, valid, None

    def lp_guided(self, values: np.ndarray) -> None:
        """A tour from an LP point: the nodes with ``y >= 1/2`` (largest first), completed greedily and
        improved by the local search; kept when it beats the incumbent."""
        y = values[self.model.L:]
        start = [int(v) for v in np.argsort(-y, kind="stable") if y[v] >= 0.5]
        self.offer(greedy_covering_tour(self.d, self.M, self.cp.depot, start=start))

    def prepare_milp(self, rc, valid) -> None:
        """Reduced-cost fixing against the incumbent: with the valid bound ``valid`` of the last LP
        (its value plus the negative reduced costs of the absent edges), every column whose reduced cost
        exceeds the room ``ub - step - valid`` is 0 in every strictly better tour: present columns are
        bounded at 0, absent edges stay out; the absent edges that may still matter become columns."""
        model, lp = self.model, self.lp
        if rc is None or not np.isfinite(self.ub):
            lp.add_edges(np.flatnonzero(~lp.active[: model.L]))  # no valid reduced costs: every edge
            return
        room = self.ub - self.step - valid + 1e-6 * max(1.0, abs(self.ub))
        lp.fix(np.flatnonzero(rc > room))
        lp.add_edges(np.flatnonzero(~lp.active[: model.L] & (rc[: model.L] <= room)))

    def run(self, small_length: float, max_root_rounds: int, root_stall_rounds: int) -> Result:
        import highspy

        self.build()
        model, h = self.model, self.lp.h
        M = highspy.HighsModelStatus

        def bound_of(lb3):  # a bound on every tour: the small tours' optimum or the >= 3-node bound
            return min(small_length, lb3, self.ub)

        lb3, rc, valid, done = self.root(small_length, max_root_rounds, root_stall_rounds)
        if done is not None:
            return done
        root_rounds = self.metrics.get("root_rounds", 0)
        # HiGHS's MIP on a large model answers its interrupt only every few seconds: no MILP phase in
        # the last fifth of the limit
        if self.deadline is not None and self.remaining() < 0.2 * self.time_limit:
            return self.result(Status.FEASIBLE, bound_of(lb3), f"highs-cover: time limit after the root "
                               f"({root_rounds} LP rounds, {self.cuts_message()} cuts)", "time_limit")
        self.prepare_milp(rc, valid)
        h.setOptionValue("presolve", "choose")
        h.setOptionValue("solver", "choose")
        h.setOptionValue("mip_rel_gap", 0.0)
        h.setOptionValue("mip_abs_gap", 1.0 - 1e-6 if self.step else 1e-9 * max(1.0, abs(self.ub)))
        self.lp.set_integer()
        rounds = 0
        while True:
            if self.out_of_time():
                return self.result(Status.FEASIBLE, bound_of(lb3), f"highs-cover: time limit before MILP round "
                                   f"{rounds + 1} ({self.cuts_message()} cuts)", "time_limit")
            rounds += 1
            self.metrics["milp_rounds"] = rounds
            cutoff = self.ub - (0.5 if self.step else 1e-9 * max(1.0, abs(self.ub)))
            h.setOptionValue("objective_bound", float(cutoff) if np.isfinite(cutoff) else highspy.kHighsInf)
            self.run_highs()
            native = h.getModelStatus()
            info = h.getInfo()
            outcome = STATUS_TABLE.get(native.name, Status.ERROR)
            msg = (f"highs-cover: {root_rounds} root LP rounds, {rounds} MILP rounds, {self.cuts_message()} cuts, "
                   f"MILP on {self.lp.num_active_edges} of {model.L} edges ({int(self.lp.fixed.sum())} more fixed); "
                   f"HiGHS {h.modelStatusToString(native)}")
            if outcome == "incumbent":
                # nothing of 3 or more nodes beats the incumbent (the cutoff removed every point)
                return self.result(Status.OPTIMAL, self.ub, msg, "optimal")
            if outcome is Status.ERROR:
                if self.best_tour is not None:
                    return self.result(Status.FEASIBLE, bound_of(lb3), msg, "error")
                return Result(Status.ERROR, message=msg, termination="error")
            db = float(info.mip_dual_bound)
            if np.isfinite(db):
                lb3 = max(lb3, db)
            cycles = []
            if info.primal_solution_status == 2:
                values = np.round(self.lp.values())
                cycles = model.cycles(values)
                self.offer([v for c in cycles for v in c])
            if outcome == "limit" or not cycles:
                if self.proves(bound_of(lb3)):
                    return self.result(Status.OPTIMAL, self.ub, msg, "optimal")
                return self.result(Status.FEASIBLE, bound_of(lb3), msg,
                                   "time_limit" if native == M.kTimeLimit or self.out_of_time() else "limit")
            if len(cycles) == 1:
                # the MILP's optimum is one tour: the optimum of the tours of 3 or more nodes
                return self.result(Status.OPTIMAL, self.ub, msg, "optimal")
            self.add_cuts(model.integer_cycle_cuts(cycles, values[model.L:]), "subtour")
