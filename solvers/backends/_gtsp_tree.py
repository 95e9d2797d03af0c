r"""The branch-and-cut tree of the ``"gtsp"`` back-end (``search="tree"``, the default): best-first over
the root LP with every cut family separated at every node; not a back-end itself.

Fischetti, Salazar & Toth (1997, §5) branch first on the node variables: a fractional ``y_v`` (the
one nearest 1/2, strong branching among the most fractional ones) gives the children ``y_v = 1``
(the cluster's other nodes drop out through its cluster row) and ``y_v = 0``; only when every
``y`` is integral is an edge ``x_e`` branched on.  Every node re-solves the same HiGHS LP (warm
started from the last basis) with its bounds and runs the cut loop of
:meth:`~solvers.backends._gtsp_lp.GtspLP.separate_round` (cluster subtours, fans, the cluster
graph's blossoms, the exact generalised subtour cuts) until nothing is violated or the bound tails
off; cuts are global rows.  An integral LP point with one cycle through every cluster updates the
incumbent, and the LP-guided heuristic runs at the first node of every ten.  A node whose bound
proves the incumbent (above ``incumbent - 1`` for integer distances) is closed, the bound being the
Lagrangian one at the LP's duals (:meth:`~solvers.backends._gtsp_lp.GtspLP.lagrangian_bound`), not the
LP's objective; at the time limit
the smallest bound of the open nodes is the proven lower bound.

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Operations Research 45(3):378–394, 1997 (§5: branching
on ``y`` first, cuts at every node).
"""

from __future__ import annotations

import heapq
import time

import numpy as np

from ._gtsp_lp import GtspLP, proves
from ._gtsp_model import lp_guided_tour
from ._gtsp_search import MipOutcome
from ._shared import bound_changes, strong_branch

__all__ = ["gtsp_tree_search"]


#: strong branching: how many of the most fractional columns are tried, and with how many dual
#: simplex iterations per child.
STRONG_CANDIDATES = 5
STRONG_ITERATIONS = 40


def _branch_column(lp: GtspLP, x, candidates=None, iterations=None):
    """The model column to branch on at the LP point ``x``: strong branching
    (:func:`solvers.backends._shared.strong_branch`) among the ``candidates`` most fractional ``y``
    (else ``x``) columns; ``None`` when ``x`` is integral."""
    L = lp.model.L
    frac = np.minimum(x - np.floor(x), np.ceil(x) - x)
    cand = L + np.flatnonzero(frac[L:] > 1e-6)
    if cand.size == 0:
        cand = np.flatnonzero(frac[:L] > 1e-6)
    if cand.size == 0:
        return None
    cand = cand[np.argsort(-frac[cand], kind="stable")][:candidates or STRONG_CANDIDATES]
    return int(strong_branch(lp.h, cand.tolist(), lp.position[cand], iterations or STRONG_ITERATIONS))


def gtsp_tree_search(lp: GtspLP, tour_length, ub_tour, ub, root_bound, step, D, *, max_rounds=30,
                     tail_rounds=3, tail_eps=1e-5, heuristic_every=10) -> MipOutcome:
    """Best-first branch-and-cut from the root LP of ``lp`` (see the module docstring).

    ``ub_tour``/``ub`` the incumbent, ``root_bound`` the root's bound, ``step`` 1 for integer
    distances (else 0), ``D`` the symmetric cluster distances of the LP-guided heuristic.  Returns a
    :class:`~solvers.backends._gtsp_search.MipOutcome` with ``state`` ``"optimal"``, ``"time_limit"`` or
    ``"stopped"`` (a node's LP failed, the message says how) and the proven bound."""
    model = lp.model
    t0 = time.perf_counter()
    ub_tour = list(ub_tour)

    def closes(b):
        return proves(b, ub, step)

    heap = [(float(root_bound), 0, ())]
    counter = 1
    current: dict = {}
    nodes = found_tours = unsafe = 0
    failure = ""  # why the search stopped before the time limit (an LP that failed twice, GtspLP.run)
    while heap:
        node_lb, _, fixes = heapq.heappop(heap)
        if closes(node_lb):
            continue
        if lp.out_of_time():
            heapq.heappush(heap, (node_lb, 0, fixes))
            break
        nodes += 1
        want = dict(fixes)
        cols, lo, hi = bound_changes(current, want, 0.0, 1.0)
        if cols.size:
            lp.set_bounds(cols, lo, hi)
        current = want
        state, x, obj, safe, hist = "ok", None, node_lb, node_lb, []
        for _ in range(max_rounds):
            st = lp.run()
            if st != "optimal":
                state = st if st in ("infeasible", "time") else "stopped"
                if state == "stopped":
                    failure = f"stopped before the time limit: HiGHS returned {st!r} on the LP of node {nodes}"
                break
            x, obj = lp.solution_values(), lp.objective()
            safe = lp.lagrangian_bound()[0]  # what prunes: the LP's value may overstate its minimum
            if closes(safe):
                state = "pruned"
                break
            if closes(obj):
                unsafe += 1
            hist.append(obj)
            if len(hist) == 1 and nodes % heuristic_every == 1:
                cand = lp_guided_tour(model, x, D)
                length = tour_length(cand)
                if length < ub:
                    ub_tour, ub = cand, length
                    found_tours += 1
                    if closes(safe):
                        state = "pruned"
                        break
            if len(hist) > tail_rounds and hist[-1] - hist[-1 - tail_rounds] < tail_eps * max(1.0, abs(obj)):
                break
            if not lp.separate_round(x, exact_gsec=False):
                break
            lp.purge_slack_cuts()
        if state in ("time", "stopped"):  # the node stays open: its bound is still valid
            heapq.heappush(heap, (node_lb, 0, fixes))
            break
        if state in ("infeasible", "pruned"):
            continue
        obj = max(min(obj, safe), node_lb)
        j = _branch_column(lp, x)
        if j is None:  # integral: one generalised tour, or cycles the next round cuts off
            cycles = model.subtours(x)
            if len(cycles) == 1 and len(cycles[0]) == model.m:
                length = tour_length(cycles[0])
                if length < ub:
                    ub_tour, ub = [int(v) for v in cycles[0]], length
                    found_tours += 1
                continue
            lp.separate_round(x)
            heapq.heappush(heap, (obj, counter, fixes))
            counter += 1
            continue
        for val in (1.0, 0.0):
            heapq.heappush(heap, (obj, counter, fixes + ((j, val),)))
            counter += 1
    if current:  # back to the root bounds
        cols = sorted(current)
        lp.set_bounds(cols, np.zeros(len(cols)), np.ones(len(cols)))
    open_lbs = [b for b, _, _ in heap if not closes(b)]
    secs = time.perf_counter() - t0
    msg = (f"branch-and-cut tree from the root bound {root_bound:.6g}: {nodes} nodes, {len(open_lbs)} open, "
           f"{found_tours} better tours found in it ({secs:.1f} s)")
    if unsafe:
        msg += f"; {unsafe} LP values that would have closed a node the Lagrangian bound did not"
    if not open_lbs:
        return MipOutcome("optimal", ub_tour, ub, ub, msg, rounds=nodes)
    bound = float(min(min(open_lbs), ub))
    if step:
        bound = float(np.ceil(bound - 1e-6))
    if failure:
        return MipOutcome("stopped", ub_tour, ub, bound, f"{failure}; {msg}", rounds=nodes)
    return MipOutcome("time_limit", ub_tour, ub, bound, msg, rounds=nodes)
