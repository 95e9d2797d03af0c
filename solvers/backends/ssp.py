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

BACKENDS = [
    Backend("ssp", FlowNetwork, "solvers.backends.ssp:solve_flow", ("scipy",), "", "exact",
            "successive shortest paths with potentials (scipy Dijkstra); best for small flow values"),
]


def solve_flow(net: FlowNetwork, *, time_limit=None, seed=None, threads=None, inner=None,
               max_augmentations: int | None = None, **options) -> Result:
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

    if options:
        raise TypeError(f"ssp takes no options {sorted(options)}")
    if (net.weight < 0).any():
        raise UnsupportedForm("ssp needs non-negative arc costs; use 'highs', 'ortools' or 'networkx'")
    t0 = time.perf_counter()
    n, E = net.num_nodes, net.num_arcs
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
    # residual arcs: 0..A-1 forward (tail→head), A..2A-1 backward (head→tail)
    r_tail = np.concatenate([tail, head])
    r_head = np.concatenate([head, tail])
    r_cost = np.concatenate([cost, -cost])
    sent = 0.0
    augment = 0
    while sent < total - 1e-9:
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            return Result(Status.NO_SOLUTION, message=f"ssp: time limit after {augment} augmentations")
        if max_augmentations is not None and augment >= max_augmentations:
            return Result(Status.NO_SOLUTION, message=f"ssp: stopped after {augment} augmentations")
        resid = np.concatenate([cap - flow, flow])
        live = np.flatnonzero(resid > 1e-12)
        u, v = r_tail[live], r_head[live]
        rc = np.maximum(r_cost[live] + pi[u] - pi[v], 0.0)
        # keep the cheapest of parallel residual arcs
        order = np.lexsort((rc, v, u))
        key = u[order].astype(np.int64) * N + v[order]
        first = np.ones(order.size, dtype=bool)
        first[1:] = key[1:] != key[:-1]
        keep = order[first]
        keys = key[first]
        graph = csr_matrix((rc[keep], (u[keep], v[keep])), shape=(N, N))
        dist, pred = dijkstra(graph, directed=True, indices=s, return_predecessors=True)
        if not np.isfinite(dist[t]):
            return Result(Status.INFEASIBLE, message=f"ssp: only {sent:g} of {total:g} units can be routed")
        # path arcs, from t back to s
        path_nodes = [t]
        while path_nodes[-1] != s:
            path_nodes.append(int(pred[path_nodes[-1]]))
        pv = np.array(path_nodes[:-1], dtype=np.int64)
        pu = np.array(path_nodes[1:], dtype=np.int64)
        pos = np.searchsorted(keys, pu * N + pv)
        arcs = live[keep[pos]]
        delta = min(float(resid[arcs].min()), total - sent)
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
