"""The flow networks of :class:`KDisjointPaths`: the window network (one node per window endpoint, seed 000
§6) and the node-split network of a general graph (unit vertex capacities)."""

from __future__ import annotations

import numpy as np

from solvers import FlowNetwork

from .solution import DisjointPathsSolution


def network(problem):
    if problem.windows is not None:
        return problem._window_network()
    return problem._split_network()


def window_network(problem):
    W = problem.windows
    net = W.timeline_network(problem.k, problem.window_weights)

    def decode(flow):
        chosen = np.flatnonzero(np.asarray(flow)[: W.m] > 1e-6)  # the support: integral flows are 0/1
        chains = W.greedy(problem.k, subset=chosen)
        if chains is None:  # pragma: no cover - impossible by the network's construction
            raise RuntimeError("flow windows do not decompose into k chains")
        return problem._solution_from_chains(chains)

    return net, decode


def split_network(problem):
    g = problem.graph
    nodes = list(g.nodes)
    index = {v: i for i, v in enumerate(nodes)}
    n = len(nodes)
    s, t = index[problem.source], index[problem.target]
    # node v: in = 2v, out = 2v+1 ; the source uses only its out-node, the target only its in-node
    edges = np.array([(index[u], index[v]) for u, v in g.edges() if u != v], dtype=np.int64).reshape(-1, 2)
    if not g.is_directed():
        edges = np.concatenate([edges, edges[:, ::-1]])
    keep = (edges[:, 1] != s) & (edges[:, 0] != t)
    edges = edges[keep]
    internal = np.array([i for i in range(n) if i not in (s, t)], dtype=np.int64)
    w = np.array([problem.vertex_weight(nodes[i]) for i in internal])
    tail = np.concatenate([2 * internal, 2 * edges[:, 0] + 1])
    head = np.concatenate([2 * internal + 1, 2 * edges[:, 1]])
    cap = np.ones(tail.size)
    cost = np.concatenate([w, np.zeros(edges.shape[0])])
    # drop the unused in-node of the source and out-node of the target
    alive = np.ones(2 * n, dtype=bool)
    alive[[2 * s, 2 * t + 1]] = False
    renumber = np.cumsum(alive) - 1
    supply = np.zeros(2 * n)
    supply[2 * s + 1], supply[2 * t] = problem.k, -problem.k
    labels = [x for v in nodes for x in ((v, "in"), (v, "out"))]
    net = FlowNetwork(2 * n - 2, renumber[tail], renumber[head], cap, cost, supply[alive],
                      node_labels=[lab for lab, a in zip(labels, alive) if a])
    n_split = internal.size

    def decode(flow):
        f = np.asarray(flow)[n_split:]
        used = edges[f > 0.5]
        succ: dict[int, list[int]] = {}
        for a, b in used.tolist():
            succ.setdefault(a, []).append(b)
        paths = []
        for first in succ.get(s, []):
            path = [s, first]
            seen = {s, first}
            while path[-1] != t:
                nxt = succ.get(path[-1])
                if not nxt or nxt[0] in seen:
                    break
                path.append(nxt[0])
                seen.add(nxt[0])
            paths.append(tuple(nodes[i] for i in path))
        return DisjointPathsSolution(tuple(paths))

    return net, decode
