"""Successive shortest paths with potentials: a min-cost-flow back-end for flows of small value.

General min-cost-flow codes (network simplex, cost scaling) pay for generality that a flow of value
k ≤ 3 does not need.  Successive shortest paths augments along a shortest residual path, k times
at most for integral data, each time by Dijkstra on reduced costs ``c_uv + π_u - π_v ≥ 0``
(scipy's compiled Dijkstra on a CSR matrix rebuilt with numpy per augmentation).  Total
O(F · (E log V)) for flow value F.

Requires non-negative arc costs (so the initial potentials are 0).  Parallel residual arcs are
reduced to the cheapest one before each Dijkstra.

References
----------
.. [1] R. K. Ahuja, T. L. Magnanti, J. B. Orlin, *Network Flows*, §9.7 (successive shortest paths).
"""

from __future__ import annotations

import time

import numpy as np

from ..errors import UnsupportedForm
from ..forms import FlowNetwork
from ..registry import Backend
from ..result import Result, Status


def non_negative_costs_only(net: FlowNetwork) -> str | None:
    """``ssp`` needs non-negative arc costs (Dijkstra with potentials from zero)."""
    return None if not (net.weight < 0).any() else "ssp needs non-negative arc costs; use 'highs', 'ortools' or 'networkx'"


BACKENDS = [
    Backend("ssp", FlowNetwork, "solvers.backends.ssp:solve_flow", ("scipy",), "", "exact",
            "successive shortest paths with potentials (scipy Dijkstra); best for small flow values",
            accepts=non_negative_costs_only),
]


def solve_flow(net: FlowNetwork, *, time_limit=None, seed=None, threads=None, inner=None,
               verbose: bool = False, max_augmentations: int | None = None) -> Result:
    """Min-cost flow by successive shortest paths.

    Returns ``INFEASIBLE`` when the supplies cannot be routed, ``NO_SOLUTION`` when the time limit
    or ``max_augmentations`` stops it first.

    Examples
    --------
    >>> net = FlowNetwork(4, tail=[0, 0, 1, 2, 1], head=[1, 2, 3, 3, 2], capacity=[1, 1, 1, 1, 1],
    ...                   weight=[1, 2, 3, 1, 0], supply=[2, 0, 0, -2])
    >>> r = solve_flow(net)
    >>> r.status.name, net.objective(r.solution)
    ('OPTIMAL', 7.0)
    """
    from scipy.sparse import csr_matrix
    from scipy.sparse.csgraph import dijkstra

    if (net.weight < 0).any():
        raise UnsupportedForm("ssp needs non-negative arc costs; use 'highs', 'ortools' or 'networkx'")
    t0 = time.perf_counter()
    n = net.num_nodes
    supply = net.supply
    src_nodes = np.flatnonzero(supply > 0)
    snk_nodes = np.flatnonzero(supply < 0)
    tail, head, cap, cost = net.tail, net.head, net.capacity.copy(), net.weight
    # a super source / sink when there are several sources or sinks
    if src_nodes.size == 1 and snk_nodes.size == 1:
        s, t, N = int(src_nodes[0]), int(snk_nodes[0]), n
        extra = 0
    else:
        s, t, N = n, n + 1, n + 2
        tail = np.concatenate([tail, np.full(src_nodes.size, s), snk_nodes])
        head = np.concatenate([head, src_nodes, np.full(snk_nodes.size, t)])
        cap = np.concatenate([cap, supply[src_nodes], -supply[snk_nodes]])
        cost = np.concatenate([cost, np.zeros(src_nodes.size + snk_nodes.size)])
        extra = src_nodes.size + snk_nodes.size
    total = float(supply[supply > 0].sum())
    A = tail.size
    flow = np.zeros(A)
    pi = np.zeros(N)
    # residual arcs: 0..A-1 forward (tail→head), A..2A-1 backward (head→tail), sorted once by
    # (u, v) so that each augmentation finds the cheapest live arc of every node pair by a
    # segmented minimum, and builds the CSR matrix without sorting again
    r_tail = np.concatenate([tail, head])
    r_head = np.concatenate([head, tail])
    r_cost = np.concatenate([cost, -cost])
    key = r_tail.astype(np.int64) * N + r_head
    order = np.argsort(key, kind="stable")
    su, sv, sc = r_tail[order], r_head[order], r_cost[order]
    new_pair = np.ones(order.size, dtype=bool)
    new_pair[1:] = (su[1:] != su[:-1]) | (sv[1:] != sv[:-1])
    starts = np.flatnonzero(new_pair)
    pair_u, pair_v = su[starts], sv[starts]
    group = np.cumsum(new_pair) - 1
    pair_key = key[order][starts]
    parallel = starts.size < order.size      # some (u, v) pair has several residual arcs
    identity = np.arange(order.size, dtype=np.int64)
    sent = 0.0
    augment = 0
    while sent < total - 1e-9:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            return Result(Status.NO_SOLUTION, message=f"ssp: time limit after {augment} augmentations")
        if max_augmentations is not None and augment >= max_augmentations:
            return Result(Status.NO_SOLUTION, message=f"ssp: stopped after {augment} augmentations")
        resid = np.concatenate([cap - flow, flow])[order]
        rc = np.where(resid > 1e-12, np.maximum(sc + pi[su] - pi[sv], 0.0), np.inf)
        if parallel:
            best = np.minimum.reduceat(rc, starts)
            # the first arc of each pair that attains the minimum
            hit = np.flatnonzero(rc == best[group])
            first_hit = np.full(starts.size, -1, dtype=np.int64)
            first_hit[group[hit][::-1]] = hit[::-1]
        else:  # every residual arc is its own (u, v) pair
            best, first_hit = rc, identity
        live_pair = np.isfinite(best)
        lu, lv, lc = pair_u[live_pair], pair_v[live_pair], best[live_pair]
        indptr = np.zeros(N + 1, dtype=np.int64)
        np.cumsum(np.bincount(lu, minlength=N), out=indptr[1:])
        graph = csr_matrix((lc, lv, indptr), shape=(N, N))
        dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
        if not np.isfinite(dist[t]):
            return Result(Status.INFEASIBLE, message=f"ssp: only {sent:g} of {total:g} units can be routed")
        pred_list = pred.tolist()
        path_nodes = [t]
        node = t
        while node != s:
            node = pred_list[node]
            path_nodes.append(node)
        pv = np.array(path_nodes[:-1], dtype=np.int64)
        pu = np.array(path_nodes[1:], dtype=np.int64)
        # pair index of (pu, pv): pairs are sorted by (u, v)
        pos = np.searchsorted(pair_key, pu * N + pv)
        arcs = order[first_hit[pos]]
        resid_path = np.concatenate([cap - flow, flow])[arcs]
        delta = min(float(resid_path.min()), total - sent)
        fwd = arcs < A
        np.add.at(flow, arcs[fwd], delta)
        np.add.at(flow, arcs[~fwd] - A, -delta)
        sent += delta
        augment += 1
        d = np.where(np.isfinite(dist), np.minimum(dist, dist[t]), dist[t])
        pi += d
    x = flow[: A - extra] if extra else flow
    if net.is_integral():
        x = np.round(x)
    return Result(Status.OPTIMAL, objective=net.objective(x), solution=x,
                  message=f"ssp: {augment} augmentations")
