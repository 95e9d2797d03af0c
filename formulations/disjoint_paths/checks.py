"""Independent checks of :class:`KDisjointPaths` answers: window paths, and the vertex-cut certificate of
infeasibility (Menger)."""

from __future__ import annotations

import networkx as nx
import numpy as np

from solvers import Verdict

from .solution import GOAL, ORIGIN, VertexCut, is_window


def verify_windows(problem, paths) -> Verdict:
    """Vectorised :meth:`verify` for window instances."""
    W = problem.windows
    v: list[str] = []
    if len(paths) != problem.k:
        v.append(f"{len(paths)} paths given, k = {problem.k} required")
    chains = []
    for i, p in enumerate(paths):
        inner = list(p[1:-1])
        if len(p) < 3 or p[0] != ORIGIN or p[-1] != GOAL:
            v.append(f"path {i} does not run from {ORIGIN!r} through windows to {GOAL!r}")
            continue
        if not all(is_window(x, W.m) for x in inner):
            v.append(f"path {i} uses a vertex that is not a window index")
            continue
        ch = np.asarray(inner, dtype=np.int64)
        if W.start[ch[0]] > 0:
            v.append(f"path {i}: no arc 'origin' -> {int(ch[0])} (window starts at {W.start[ch[0]]})")
        if W.end[ch[-1]] < W.length:
            v.append(f"path {i}: no arc {int(ch[-1])} -> 'goal' (window ends at {W.end[ch[-1]]})")
        a, b = ch[:-1], ch[1:]
        bad = np.flatnonzero(~((W.start[b] <= W.end[a]) & (W.end[a] < W.end[b])))
        if bad.size:
            j = int(bad[0])
            v.append(f"path {i}: no arc {int(a[j])} -> {int(b[j])} (windows do not overlap forward)")
        chains.append(ch)
    used = np.concatenate(chains) if chains else np.zeros(0, dtype=np.int64)
    uniq, counts = np.unique(used, return_counts=True)
    if (counts > 1).any():
        v.append(f"vertex {int(uniq[counts > 1][0])} is used twice")
    objective = float(problem.window_weights[uniq].sum())
    return Verdict(not v, objective, tuple(v))


def infeasibility_certificate(problem) -> VertexCut | None:
    """A vertex cut smaller than ``k`` (Menger), or None when ``k`` disjoint paths exist."""
    if problem.windows is not None:
        gap = problem.windows.coverage_gap(problem.k)
        if gap is None:
            return None
        mid = 0.5 * (gap[0] + gap[1])
        return VertexCut(frozenset(int(j) for j in problem.windows.covering(mid)), False, gap)
    g = problem.graph
    h = nx.DiGraph()
    direct = g.has_edge(problem.source, problem.target)
    for u in g.nodes:
        if u not in (problem.source, problem.target):
            h.add_edge((u, "in"), (u, "out"), capacity=1)
    arcs = list(g.edges()) + ([] if g.is_directed() else [(b, a) for a, b in g.edges()])
    for a, b in arcs:
        if (a, b) == (problem.source, problem.target) or a == problem.target or b == problem.source or a == b:
            continue
        h.add_edge(a if a == problem.source else (a, "out"), b if b == problem.target else (b, "in"))
    if problem.source not in h or problem.target not in h:
        cut_value, cut_nodes = 0, set()
    else:
        cut_value, (reach, _) = nx.minimum_cut(h, problem.source, problem.target)
        cut_nodes = {u[0] for u in reach if isinstance(u, tuple) and u[1] == "in"
                     and (u[0], "out") not in reach}
    if cut_value + int(direct) >= problem.k:
        return None
    return VertexCut(frozenset(cut_nodes), direct)


def verify_certificate(problem, certificate: VertexCut) -> Verdict:
    """Valid when the cut is smaller than ``k`` and removing it separates source from target."""
    v: list[str] = []
    if not isinstance(certificate, VertexCut):
        return Verdict(False, None, (f"not a VertexCut: {certificate!r}",))
    if certificate.size >= problem.k:
        v.append(f"cut of size {certificate.size} does not show fewer than k = {problem.k} paths")
    if problem.windows is not None:
        if certificate.stretch is None:
            v.append("window certificate needs the stretch")
        else:
            mid = 0.5 * (certificate.stretch[0] + certificate.stretch[1])
            if set(problem.windows.covering(mid).tolist()) != set(certificate.vertices):
                v.append("the vertices are not the windows that see the stretch")
    else:
        h = nx.DiGraph(problem.graph) if problem.graph.is_directed() else nx.Graph(problem.graph)
        h.remove_nodes_from(certificate.vertices)
        if certificate.direct_edge and h.has_edge(problem.source, problem.target):
            h.remove_edge(problem.source, problem.target)
        if problem.source in h and problem.target in h and nx.has_path(h, problem.source, problem.target):
            v.append("source and target are still connected after removing the cut")
    return Verdict(not v, None, tuple(v))
