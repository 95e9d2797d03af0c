r"""``"gtsp"``: exact generalised TSP by branch-and-cut on HiGHS (exactly one node per cluster).

The formulation is the node–edge model of Fischetti, Salazar & Toth (1997) for the E-GTSP.  With
``y_v`` = node ``v`` is visited and ``x_e`` = edge ``e`` (between nodes of *different* clusters) is
used:

.. math::

    \min \sum_e d_e x_e \quad\text{s.t.}\quad
    \sum_{v \in C_k} y_v = 1 \;\; (\text{every cluster}),\qquad
    x(\delta(v)) = 2 y_v \;\; (\text{every node}),\qquad
    x(\delta(S)) \ge 2 \;\; (S = \text{a union of clusters}, \emptyset \ne S \ne V),\qquad
    x(v : C_k) \le y_v \;\; (\text{fans}),

with binary ``x, y``.  For asymmetric distances the arcs are directed, in- and out-degree equal
``y_v`` and every cut is halved (``x(\delta^+(S)) \ge 1``).

**Root.**  The LP relaxation is tightened to convergence (FST §3–4) by, each round:

* the subtour cuts of cluster unions, exactly on the cluster-contracted support graph (components,
  then the phase cuts of Stoer–Wagner);
* the fans (one edge at most from a visited node to the one visited node of a cluster);
* the blossoms of the cluster-contracted graph (a generalised tour is a Hamiltonian cycle on the
  clusters, so TSP inequalities on :math:`X_{hl} = x(C_h : C_l)` hold; Padberg–Hong's heuristic),
  and, where none is violated, its combs (the TSP comb heuristics of :mod:`solvers.tours.combs`
  with teeth and handles from the incumbent's cluster sequence; 31pr152: root bound 50957 -> 51123,
  proven in 37 s instead of open at 60 s);
* when no cluster cut is violated, the generalised subtour elimination cuts in their E-GTSP form
  :math:`x(\delta(S)) \ge 2\,(y(S \cap C_h) + y(C_l \setminus S) - 1)` (which contain the node
  form :math:`2(y_i + y_j - 1)` and :math:`x(\delta(S)) \ge 2 y_i`), separated exactly by one
  maximum flow per cluster pair (:meth:`GtspCutModel.separate_gsec`).

Every cut is written on the smaller side with the degree equations (:math:`x(E(S))`), so rows stay
sparse; cuts slack for several rounds are dropped.  An LP-guided heuristic (the greedy cluster order
on the weights :math:`X_{hl}`, then the best nodes and 2-opt/Or-opt) updates the incumbent, and
reduced-cost fixing against it deletes every column that no better tour can use.  With integer
distances a bound above ``incumbent - 1`` proves the incumbent optimal: on GTSPLIB 39rat195 the
root alone proves 854.

**Incumbent.**  From ``LKH_MIN_CLUSTERS`` clusters on (elkai installed, no ``initial_tour`` given)
the first incumbent is LKH's tour of the Noon–Bean ATSP (:mod:`solvers.backends._gtsp_lkh`), when
shorter than the built-in heuristic's: a proof then only has to lift the bound to the optimum.

**Search** (when the root does not close the gap, or after ``root_time_share`` of the time limit). For
symmetric distances (``search="auto"``, or ``"tree"``) a best-first branch-and-cut over the same LP,
branching on the node variables ``y`` first and separating every family above at every node, the
generalised subtour cuts there by the fundamental cuts of a Gomory–Hu tree, then (where they find
none) exactly by one flow per cluster pair (:mod:`solvers.backends._gtsp_tree`; the flows are
OR-Tools' when installed, :mod:`solvers.tours.flows`); the smallest bound of its open nodes is the bound at a time limit.
For asymmetric distances (or ``"mip"``), HiGHS's MIP on a fresh model with the columns that survived
reduced-cost fixing, the root cuts and the cutoff "shorter than the incumbent"; an integer point with
subtours (seen by HiGHS's improving-solution callback, which interrupts it; HiGHS 1.16 has no
lazy-constraint callback) gets the cluster-union cut of each of its cycles, and the MIP is solved again,
until it is infeasible (the incumbent is optimal) or its optimum is one tour
(:mod:`solvers.backends._gtsp_search`). The MIP's dual bound is valid throughout, so a time limit gives
``FEASIBLE`` with the best tour, that bound and ``termination == "time_limit"`` (before any LP is
solved, the degree bound of :func:`~solvers.backends._gtsp_model.degree_bound`); the interrupt callback
stops HiGHS at the deadline.

Clusters of one node give the plain TSP; without ``clusters`` every node is its own cluster.

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Operations Research 45(3):378–394, 1997.
"""

from __future__ import annotations

import importlib.util
import logging
import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import TourProblem
from ..registry import Backend
from ..result import Result, Status
from ..tours.gtsp import cluster_distances, gtsp_clusters, heuristic_gtsp_tour
from ._gtsp_lkh import lkh_gtsp_tour
from ._gtsp_lp import GtspLP
from ._gtsp_lp import proves as bound_proves
from ._gtsp_model import GtspCutModel, degree_bound, lp_guided_tour
from ._gtsp_search import gtsp_mip_search
from ._gtsp_tree import gtsp_tree_search
from ._shared import closed_single_salesman_only

BACKENDS = [
    Backend("gtsp", TourProblem, "solvers.backends.highs_gtsp:solve_gtsp", ("highspy",), "highs",
            "exact", "generalised TSP (one node per cluster) by branch-and-cut on HiGHS with cluster cuts", accepts=closed_single_salesman_only),
]

_log = logging.getLogger(__name__)

__all__ = ["ASYMMETRIC_LKH_RUNS", "SYMMETRIC_LKH_RUNS", "LKH_MIN_CLUSTERS", "MIP_MAX_COLUMNS", "solve_gtsp"]

#: From this many clusters on, the first incumbent comes from LKH (when elkai is installed).
LKH_MIN_CLUSTERS = 20

#: LKH's RUNS for the first incumbent of a symmetric and of an asymmetric instance (``lkh_runs=None``).
SYMMETRIC_LKH_RUNS = 1
ASYMMETRIC_LKH_RUNS = 5

#: With a time limit, the root hands over to the MIP after ``root_time_share`` of it only when at most
#: this many columns are left (a larger MIP takes longer to build and presolve than it can use), and a
#: larger MIP is started only with a quarter of the time limit left.
MIP_MAX_COLUMNS = 40_000


def solve_gtsp(tp: TourProblem, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
               max_root_rounds: int = 1000, root_stall_rounds: int = 40, root_stall_tolerance: float = 1e-4,
               root_time_share: float = 0.5, initial_tour=None, lkh_runs: int | None = None, search: str = "auto",
               **options) -> Result:
    """Solve a closed single-salesman (generalised) TSP exactly by branch-and-cut on HiGHS.

    The root LP is tightened to convergence with the cluster subtour cuts, fans, the generalised
    subtour elimination cuts (exact maximum-flow separation) and the blossoms of the cluster graph;
    an LP-guided heuristic updates the incumbent on the way, and the search stops as soon as the
    bound proves it optimal (with integer distances, a bound above ``incumbent - 1`` does).  Otherwise
    reduced-cost fixing against the incumbent shrinks the model and the MILP is re-solved with the
    subtour cuts of its integer solutions until its optimum is one tour.

    Parameters
    ----------
    tp : TourProblem
        A closed single-salesman tour problem; ``tp.clusters`` (every node its own cluster when
        absent) are visited exactly once each.
    time_limit, seed, threads
        Seconds for the whole solve (a limit that is hit gives ``FEASIBLE`` with the best tour and
        the proven bound), HiGHS's random seed and thread count.
    max_root_rounds, root_stall_rounds, root_stall_tolerance
        The root cut loop stops after ``max_root_rounds`` LP solves, or when the bound has risen by
        at most ``root_stall_tolerance`` (relative) over the last ``root_stall_rounds``, or (with a
        time limit) after ``root_time_share`` of the time limit once reduced-cost fixing has left at
        most ``MIP_MAX_COLUMNS`` columns.
    initial_tour : sequence of int, optional
        A node order (e.g. from ``"gtsp-lkh"``) that replaces the built-in heuristic as the first
        incumbent when it is shorter.
    lkh_runs : int, optional
        Without ``initial_tour``, with at least ``LKH_MIN_CLUSTERS`` clusters and elkai installed,
        the first incumbent is LKH's tour of the Noon–Bean ATSP with this many RUNS (within 30 % of
        the time limit), when shorter than the built-in heuristic's; 0 turns this off.  Default:
        1 for symmetric distances, ``ASYMMETRIC_LKH_RUNS`` for asymmetric ones (their proof is
        HiGHS's MIP, which prunes by the incumbent: on GTSPLIB ``test`` RUNS = 1 gives 590447,
        RUNS = 5 590299).
    search : {"auto", "tree", "mip"}
        After the root: ``"tree"`` the branch-and-cut of :mod:`solvers.backends._gtsp_tree`
        (branching on ``y`` first, every cut family at every node); ``"mip"`` HiGHS's MIP with the
        root cuts and the subtour cuts of its integer points (:mod:`solvers.backends._gtsp_search`);
        ``"auto"`` (default) the tree for symmetric distances, the MIP for asymmetric ones (GTSPLIB
        ``test``, 266 nodes, at 480 s: bound 589713 by the tree, 590062 by the MIP; 35si175 and
        40krob200 proven by the tree in 12 s and 41 s, open after 120 s in the MIP).  Another value
        is a ``ValueError`` before any solving.
    verbose : bool
        HiGHS's log of every LP and MIP solve (``output_flag``).
    **options
        Passed to HiGHS verbatim (e.g. ``mip_rel_gap``: a positive gap gives ``FEASIBLE`` unless the
        bound still proves the tour); a name HiGHS does not know is a ``TypeError``.

    Returns
    -------
    Result
        ``OPTIMAL`` with ``bound == objective`` when proved; the raw solution is the node order.

    Examples
    --------
    >>> d = np.array([[0, 3, 4, 7, 8, 2], [3, 0, 6, 5, 3, 9], [4, 6, 0, 4, 2, 6],
    ...               [7, 5, 4, 0, 1, 7], [8, 3, 2, 1, 0, 4], [2, 9, 6, 7, 4, 0]], float)
    >>> r = solve_gtsp(TourProblem(d, clusters=[np.array([0, 1]), np.array([2, 3]), np.array([4, 5])]))
    >>> r.status.name, r.objective, r.bound
    ('OPTIMAL', 9.0, 9.0)
    """

    if not tp.closed or tp.salesmen != 1:
        raise UnsupportedForm("back-end 'gtsp' solves closed single-salesman tours only")
    if search not in ("auto", "tree", "mip"):
        raise ValueError(f"search must be 'auto', 'tree' or 'mip', got {search!r}")
    clusters = gtsp_clusters(tp)
    m = len(clusters)
    t_start = time.perf_counter()
    if m <= 2:
        best = None
        for a in clusters[0]:
            for b in (clusters[1] if m == 2 else [None]):
                order = [int(a)] if b is None else [int(a), int(b)]
                length = tp.length(order)
                if best is None or length < best[0]:
                    best = (length, order)
        return Result(Status.OPTIMAL, objective=best[0], bound=best[0], solution=best[1],
                      message="gtsp: enumerated (at most two clusters)")
    model = GtspCutModel(tp, clusters)
    if search == "auto":
        search = "tree" if model.symmetric else "mip"
    link_cost = model.d[model.i, model.j]
    # with integer distances every tour length is an integer: a bound above ub - 1 proves ub
    step = 1.0 if np.array_equal(link_cost, np.round(link_cost)) else 0.0
    if verbose:
        options = {**options, "output_flag": True}

    def remaining():
        return None if time_limit is None else time_limit - (time.perf_counter() - t_start)

    lp = GtspLP(model, threads, seed, options, remaining)  # resets HiGHS's process-wide pool to `threads`
    h = lp.h
    out_of_time, cuts_message = lp.out_of_time, lp.cuts_message

    ub_tour = heuristic_gtsp_tour(model.d, clusters)
    if lkh_runs is None:
        lkh_runs = SYMMETRIC_LKH_RUNS if model.symmetric else ASYMMETRIC_LKH_RUNS
    if initial_tour is None and lkh_runs and m >= LKH_MIN_CLUSTERS and importlib.util.find_spec("elkai"):
        budget = None if time_limit is None else 0.3 * remaining()
        initial_tour = lkh_gtsp_tour(model.d, clusters, seed=seed, runs=lkh_runs, time_limit=budget)
    if initial_tour is not None and tp.length(list(initial_tour)) < tp.length(ub_tour):
        ub_tour = [int(v) for v in initial_tour]
    ub = tp.length(ub_tour)
    lp.cluster_order = model.cluster_of[np.asarray(ub_tour)]

    def proves(lb):
        """True when the lower bound ``lb`` proves the incumbent optimal."""
        return bound_proves(lb, ub, step)

    D = cluster_distances(model.d, clusters)
    D = D + D.T
    history: list[float] = []
    best = -np.inf  # the best Lagrangian bound of the root's LPs (GtspLP.lagrangian_bound)
    lp_current = False  # the last LP solve saw every row added so far
    root_deadline = None if time_limit is None else t_start + root_time_share * time_limit
    for _ in range(max_root_rounds):
        if out_of_time() or (root_deadline is not None and time.perf_counter() > root_deadline
                             and int((~lp.fixed).sum()) <= MIP_MAX_COLUMNS):
            break  # (past its share of the time limit the root hands over to a MIP small enough)
        if len(history) > root_stall_rounds and history[-1] - history[-1 - root_stall_rounds] \
                <= root_stall_tolerance * max(1.0, abs(history[-1])):
            break  # tailing off: hand over to branching
        state = lp.run()
        if state == "infeasible" and lp.fixed.any():
            return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                          message=f"gtsp: no tour better than the incumbent is left after reduced-cost fixing "
                                  f"({int(lp.fixed.sum())} columns fixed, {cuts_message()} cuts)")
        if state != "optimal":
            lp_current = False
            break
        lp_current = True
        x = lp.solution_values()
        history.append(lp.objective())  # the tailing-off test
        lagrangian = lp.lagrangian_bound()  # the bound (valid however exactly the LP was solved), before the purge
        lb = lagrangian[0]
        best = max(best, lb)
        lp.purge_slack_cuts()
        if out_of_time():
            break
        if len(history) % 4 == 1:  # the LP-guided heuristic every fourth round
            cand = lp_guided_tour(model, x, D)
            if tp.length(cand) < ub:
                ub_tour, ub = cand, tp.length(cand)
        _log.debug("root round %d: bound %.4f, incumbent %g, %d rows, %d columns fixed, %.2f s, cuts %s",
                   len(history), lb, ub, h.getNumRow(), int(lp.fixed.sum()), time.perf_counter() - t_start, lp.counts)
        if proves(lb):
            return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                          message=f"gtsp: root bound proves the tour optimal ({len(history)} LP rounds, "
                                  f"{cuts_message()} cuts)")
        lp.fix_by_reduced_cost(ub, step, lagrangian)
        found = lp.separate_round(x)
        if found:
            lp_current = False
        else:
            break
    # after fixing, an LP value bounds only the tours shorter than the incumbent: min(lb, ub) is global
    root_bound = min(best, ub) if history else degree_bound(model)
    if history and proves(best):
        return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                      message=f"gtsp: root bound proves the tour optimal ({cuts_message()} cuts)")
    if out_of_time():
        return Result(Status.FEASIBLE, objective=ub, bound=root_bound, solution=ub_tour, termination="time_limit",
                      message=f"gtsp: time limit in the root cut loop ({cuts_message()} cuts)"
                              f"{'' if history else '; bound: the degree bound (no root LP finished)'}")
    state = lp.status() if lp_current else lp.run()
    if state == "infeasible" and lp.fixed.any():
        return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                      message=f"gtsp: no tour better than the incumbent is left after reduced-cost fixing "
                              f"({int(lp.fixed.sum())} columns fixed, {cuts_message()} cuts)")
    if state == "optimal":
        lb = lp.lagrangian_bound()[0]
        root_bound = min(lb, ub) if root_bound is None else max(root_bound, min(lb, ub))
        if proves(lb):
            return Result(Status.OPTIMAL, objective=ub, bound=ub, solution=ub_tour,
                          message=f"gtsp: root bound proves the tour optimal ({cuts_message()} cuts)")
        lp.fix_by_reduced_cost(ub, step)
    nfixed = int(lp.fixed.sum())
    if search == "tree" and not out_of_time():
        out = gtsp_tree_search(lp, tp.length, ub_tour, ub, root_bound, step, D)
        return _outcome_result(out, f"{cuts_message()} cuts (root and tree), {nfixed} columns fixed at the root",
                               search, lp.counts, root_bound)
    if out_of_time() or (time_limit is not None and int((~lp.fixed).sum()) > MIP_MAX_COLUMNS
                         and remaining() < 0.25 * time_limit):
        # (a MIP this large takes longer to build and presolve than the time left; HiGHS's presolve
        # does not stop at the time limit reliably)
        return Result(Status.FEASIBLE, objective=ub, bound=root_bound, solution=ub_tour, termination="time_limit",
                      message=f"gtsp: time limit at the end of the root ({cuts_message()} cuts, {nfixed} columns "
                              f"fixed){'' if history else '; bound: the degree bound (no root LP finished)'}")
    deadline = None if time_limit is None else t_start + time_limit
    out = gtsp_mip_search(model, lp.base, lp.pool, ~lp.fixed, None, tp.length, ub_tour, root_bound, step,
                          threads=threads, seed=seed, options=options, deadline=deadline)
    return _outcome_result(out, f"{cuts_message()} root cuts, {nfixed} columns fixed", search, lp.counts, root_bound)


def _outcome_result(out, cuts_text: str, search: str, cut_counts: dict, root_bound) -> Result:
    """The :class:`Result` of the search after the root; ``metrics`` holds the search (``"tree"``:
    its node count; ``"mip"``: its MIP rounds), the root bound and the cut counts."""
    text = f"{cuts_text}; {out.message}"
    metrics = {"search": search, "root_bound": root_bound, "cut_families": dict(cut_counts),
               ("nodes" if search == "tree" else "mip_rounds"): out.rounds}
    if out.state == "optimal":
        return Result(Status.OPTIMAL, objective=out.length, bound=out.length, solution=out.tour,
                      message=f"gtsp: optimal ({text})", metrics=metrics)
    if out.state == "infeasible":
        return Result(Status.INFEASIBLE, message=f"gtsp: infeasible ({text})", metrics=metrics)
    where = "the branch-and-cut tree" if search == "tree" else "the MIP"
    return Result(Status.FEASIBLE, objective=out.length, bound=out.bound, solution=out.tour,
                  termination="time_limit" if out.state == "time_limit" else "other", metrics=metrics,
                  message=f"gtsp: {'time limit' if out.state == 'time_limit' else 'stopped'} in {where} ({text})")
