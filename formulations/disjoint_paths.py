"""k internally vertex-disjoint paths of least total vertex weight — uniform landmark selection.

In the landmark selection problem (LSP) of Deng, Milios and Mirzaian the robot must track ``k``
landmarks at every point of its path.  With every acquisition costing 1 (the *uniform* version,
§3) this is a graph problem: nodes are the window intervals plus an origin and a goal, an arc joins
two overlapping windows (a switch), and the answer is ``k`` internally vertex-disjoint
origin→goal paths with the fewest vertices.  On a general graph it is a min-cost flow after node
splitting; on window intervals the paper's GREEDY is optimal (Theorem 3.1).

.. math::

    \\min \\sum_{i=1}^{k} \\sum_{v \\in P_i \\setminus \\{s, t\\}} w_v
    \\quad\\text{over } k \\text{ } s\\text{–}t \\text{ paths } P_1, \\dots, P_k
    \\text{ sharing no vertex but } s, t .

References
----------
.. [1] X. Deng, E. Milios, A. Mirzaian, "Landmark Selection Strategies for Path Execution",
   §2 (window intervals), §3 (uniform LSP, GREEDY, Theorem 3.1), Appendix A (proof).
.. [2] K. Menger (1927): the largest number of internally vertex-disjoint s–t paths equals the
   smallest s–t vertex cut; used for the infeasibility certificate.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Hashable, Iterable, Sequence

import networkx as nx
import numpy as np

from solvers import FlowNetwork, LinearProgram, Model, Result, Status, Verdict, flow_to_lp, method

from .common.validation import check_int
from .common.windows import Schedule, WindowIntervals

__all__ = ["KDisjointPaths", "DisjointPathsSolution", "VertexCut"]

ORIGIN, GOAL = "origin", "goal"


@dataclass(frozen=True)
class VertexCut:
    """Menger certificate of infeasibility: removing ``vertices`` (and the direct source–target
    edge, when there is one) separates source from target, and ``len(vertices) + direct_edge < k``.

    For window instances ``stretch`` is the part of the path seen by fewer than ``k`` landmarks and
    ``vertices`` are the windows that see its midpoint.
    """

    vertices: frozenset
    direct_edge: bool = False
    stretch: tuple[float, float] | None = None

    @property
    def size(self) -> int:
        """Number of disjoint paths the cut allows at most."""
        return len(self.vertices) + int(self.direct_edge)


@dataclass(frozen=True, eq=False)
class DisjointPathsSolution:
    """``k`` source→target paths; for window instances also the tracking schedule.

    Attributes
    ----------
    paths : tuple of tuple
        Each path lists its vertices from source to target (window indices for window instances,
        between ``"origin"`` and ``"goal"``).
    schedule : Schedule or None
        Which landmarks are tracked on each stretch of the path (window instances).
    """

    paths: tuple[tuple[Hashable, ...], ...]
    schedule: Schedule | None = None

    @property
    def internal_vertices(self) -> list[Hashable]:
        """Every vertex of every path except the two ends."""
        return [v for p in self.paths for v in p[1:-1]]

    def __str__(self) -> str:
        if self.schedule is not None:
            return str(self.schedule)
        return "\n".join(" -> ".join(map(str, p)) for p in self.paths)

    def plot(self, ax=None, graph: nx.Graph | None = None, pos: dict | None = None):
        """Draw the schedule (window instances, like the paper's Fig. 2) or the paths on ``graph``."""
        import matplotlib.pyplot as plt

        if self.schedule is not None:
            return self.schedule.plot(ax=ax)
        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        g = graph if graph is not None else nx.DiGraph([e for p in self.paths for e in zip(p[:-1], p[1:])])
        pos = pos or nx.spring_layout(g, seed=0)
        nx.draw_networkx(g, pos, ax=ax, node_color="0.85", edge_color="0.7", node_size=300, font_size=8)
        cmap = plt.get_cmap("tab10")
        for i, p in enumerate(self.paths):
            nx.draw_networkx_edges(g, pos, edgelist=list(zip(p[:-1], p[1:])), ax=ax, edge_color=[cmap(i % 10)],
                                   width=3)
        ax.set_axis_off()
        return ax


@dataclass(frozen=True, eq=False)
class KDisjointPaths(Model):
    """k internally vertex-disjoint source→target paths of least total internal vertex weight.

    Parameters
    ----------
    graph : networkx.Graph or networkx.DiGraph
        Directed or undirected; vertex weights in the node attribute ``weight`` (default 1).
        None for window instances built by :meth:`from_windows`.
    source, target : hashable
        The two ends, shared by all paths.
    k : int
        Number of paths, ``k >= 1``.
    weight : str
        Node attribute holding the vertex weight (non-negative, finite; missing means 1).
    windows : WindowIntervals, optional
        Set by :meth:`from_windows`: the window-interval instance of the LSP.
    window_weights : numpy.ndarray, optional
        Acquisition cost of each window (window instances; default 1).

    Raises
    ------
    ValueError
        ``k < 1``; ``source == target``; source or target not in the graph; a negative, NaN or
        infinite weight; bad windows (see :class:`~formulations.common.windows.WindowIntervals`).

    Examples
    --------
    >>> import networkx as nx
    >>> g = nx.DiGraph([("s", "a"), ("a", "t"), ("s", "b"), ("b", "t"), ("s", "c"), ("c", "b")])
    >>> p = KDisjointPaths(g, "s", "t", k=2)
    >>> r = p.solve("ssp")
    >>> r.status.name, r.objective
    ('OPTIMAL', 2.0)
    >>> sorted(r.solution.paths)
    [('s', 'a', 't'), ('s', 'b', 't')]
    >>> KDisjointPaths(g, "s", "t", k=3).solve("highs").status.name
    'INFEASIBLE'

    Window intervals (the paper's Fig. 2 kind of instance):

    >>> w = KDisjointPaths.from_windows([("L1", 0, 5), ("L2", 3, 9), ("L3", 0, 4), ("L4", 8, 12)], k=1)
    >>> r = w.solve("greedy")
    >>> r.status.name, r.objective, [s[2] for s in r.solution.schedule.stretches]
    ('OPTIMAL', 3.0, [('L1',), ('L2',), ('L4',)])
    """

    graph: nx.Graph | None
    source: Hashable = ORIGIN
    target: Hashable = GOAL
    k: int = 1
    weight: str = "weight"
    windows: WindowIntervals | None = None
    window_weights: np.ndarray | None = field(default=None, repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", check_int("k", self.k, minimum=1))
        if self.windows is not None:
            if not isinstance(self.windows, WindowIntervals):
                raise TypeError("windows must be a WindowIntervals (use KDisjointPaths.from_windows)")
            ww = np.ones(self.windows.m) if self.window_weights is None else np.asarray(self.window_weights, float)
            if ww.shape != (self.windows.m,):
                raise ValueError(f"window_weights must have {self.windows.m} entries, got shape {ww.shape}")
            _check_weights(ww, "window_weights")
            ww.setflags(write=False)
            object.__setattr__(self, "window_weights", ww)
            object.__setattr__(self, "source", ORIGIN)
            object.__setattr__(self, "target", GOAL)
            return
        g = self.graph
        if not isinstance(g, nx.Graph):
            raise TypeError(f"graph must be a networkx Graph or DiGraph, got {type(g).__name__}")
        if g.is_multigraph():
            raise TypeError("graph must be a simple Graph or DiGraph, not a multigraph")
        for name in ("source", "target"):
            node = getattr(self, name)
            if node not in g:
                raise ValueError(f"{name} = {node!r} is not a node of the graph")
        if self.source == self.target:
            raise ValueError(f"source and target must differ, both are {self.source!r}")
        w = np.array([float(d.get(self.weight, 1.0)) for _, d in g.nodes(data=True)])
        if w.size:
            bad = np.flatnonzero(~np.isfinite(w) | (w < 0))
            if bad.size:
                node = list(g.nodes)[int(bad[0])]
                raise ValueError(f"weight of node {node!r} = {w[bad[0]]} must be finite and non-negative")

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_windows(cls, windows: Iterable[Sequence[Any]] | WindowIntervals, k: int, length: float | None = None,
                     weights: Sequence[float] | None = None,
                     landmarks: Iterable[Hashable] | None = None) -> "KDisjointPaths":
        """The uniform (or window-weighted) LSP on window intervals.

        Parameters
        ----------
        windows : iterable of (landmark, start, end) or WindowIntervals
            Window intervals along a path from 0 (origin) to ``length`` (goal).
        k : int
            Landmarks to track at every point.
        length : float, optional
            Path length; None takes the largest window end.
        weights : sequence of float, optional
            Acquisition cost per window (default 1: the uniform version of §3).
        landmarks : iterable, optional
            Known landmark labels; a window naming another one is an error.
        """
        if not isinstance(windows, WindowIntervals):
            windows = WindowIntervals.from_tuples(windows, length=length, landmarks=landmarks)
        return cls(None, ORIGIN, GOAL, k, windows=windows, window_weights=weights)

    @property
    def is_window_instance(self) -> bool:
        """True for instances built from window intervals."""
        return self.windows is not None

    @property
    def is_uniform(self) -> bool:
        """True when every vertex has the same weight (GREEDY is then optimal)."""
        if self.windows is not None:
            return bool(np.all(self.window_weights == self.window_weights[0]))
        return False

    def vertex_weight(self, v: Hashable) -> float:
        """Weight of vertex ``v`` (window index for window instances)."""
        if self.windows is not None:
            return float(self.window_weights[v])
        return float(self.graph.nodes[v].get(self.weight, 1.0))

    def to_graph(self) -> nx.DiGraph:
        """The interval graph of a window instance (arc u→v when v overlaps u and ends later);
        the graph itself for graph instances."""
        if self.windows is None:
            return self.graph
        W = self.windows
        g = nx.DiGraph()
        g.add_node(ORIGIN)
        g.add_node(GOAL)
        g.add_nodes_from((u, {"weight": float(self.window_weights[u]), "landmark": W.landmark[u]})
                         for u in range(W.m))
        tails, heads = W.overlap_arcs()
        g.add_edges_from(zip(tails.tolist(), heads.tolist()))
        g.add_edges_from((ORIGIN, int(u)) for u in np.flatnonzero(W.start <= 0))
        g.add_edges_from((int(u), GOAL) for u in np.flatnonzero(W.end >= W.length))
        return g

    # ------------------------------------------------------------------ compile
    def forms(self):
        return (FlowNetwork, LinearProgram)

    def compile(self, form):
        """Compile to a :class:`~solvers.FlowNetwork` (node splitting, or for window instances the
        O(m) timeline network) or to its :class:`~solvers.LinearProgram`."""
        net, decode = self._network
        if form is FlowNetwork:
            return net, decode
        if form is LinearProgram:
            return flow_to_lp(net), decode
        raise TypeError(f"KDisjointPaths does not compile to {form.__name__}")

    @cached_property
    def _network(self):
        if self.windows is not None:
            return self._window_network()
        return self._split_network()

    def _window_network(self):
        W = self.windows
        net = W.timeline_network(self.k, self.window_weights)

        def decode(flow):
            chosen = np.flatnonzero(np.asarray(flow)[: W.m] > 1e-6)  # the support: integral flows are 0/1
            chains = W.greedy(self.k, subset=chosen)
            if chains is None:  # pragma: no cover - impossible by the network's construction
                raise RuntimeError("flow windows do not decompose into k chains")
            return self._solution_from_chains(chains)

        return net, decode

    def _split_network(self):
        g = self.graph
        nodes = list(g.nodes)
        index = {v: i for i, v in enumerate(nodes)}
        n = len(nodes)
        s, t = index[self.source], index[self.target]
        # node v: in = 2v, out = 2v+1 ; the source uses only its out-node, the target only its in-node
        edges = np.array([(index[u], index[v]) for u, v in g.edges() if u != v], dtype=np.int64).reshape(-1, 2)
        if not g.is_directed():
            edges = np.concatenate([edges, edges[:, ::-1]])
        keep = (edges[:, 1] != s) & (edges[:, 0] != t)
        edges = edges[keep]
        internal = np.array([i for i in range(n) if i not in (s, t)], dtype=np.int64)
        w = np.array([self.vertex_weight(nodes[i]) for i in internal])
        tail = np.concatenate([2 * internal, 2 * edges[:, 0] + 1])
        head = np.concatenate([2 * internal + 1, 2 * edges[:, 1]])
        cap = np.ones(tail.size)
        cost = np.concatenate([w, np.zeros(edges.shape[0])])
        # drop the unused in-node of the source and out-node of the target
        alive = np.ones(2 * n, dtype=bool)
        alive[[2 * s, 2 * t + 1]] = False
        renumber = np.cumsum(alive) - 1
        supply = np.zeros(2 * n)
        supply[2 * s + 1], supply[2 * t] = self.k, -self.k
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

    def _solution_from_chains(self, chains) -> DisjointPathsSolution:
        paths = tuple((ORIGIN, *map(int, ch), GOAL) for ch in chains)
        return DisjointPathsSolution(paths, self.windows.schedule(chains))

    # ------------------------------------------------------------------ methods
    @method("greedy", kind="exact", applies=lambda self: self.is_window_instance and self.is_uniform)
    def _greedy(self, *, time_limit=None, seed=None, threads=None, **options) -> Result:
        """The paper's GREEDY (§3), optimal for the uniform LSP on window intervals (Theorem 3.1)."""
        chains = self.windows.greedy(self.k)
        if chains is None:
            return Result(Status.INFEASIBLE, certificate=self.infeasibility_certificate(),
                          message="GREEDY: fewer than k landmarks visible somewhere on the path")
        sol = self._solution_from_chains(chains)
        objective = float(sum(self.window_weights[j] for ch in chains for j in ch))
        return Result(Status.OPTIMAL, solution=sol, bound=objective, message="GREEDY (Theorem 3.1: optimal)")

    # ------------------------------------------------------------------ verify
    def verify(self, solution: DisjointPathsSolution) -> Verdict:
        """Check ``k`` paths from source to target along arcs of the graph (overlapping windows with
        increasing right ends for window instances), internally vertex-disjoint, and recompute the
        total internal vertex weight."""
        v: list[str] = []
        paths = getattr(solution, "paths", None)
        if paths is None:
            return Verdict(False, None, ("solution has no paths",))
        if self.windows is not None:
            return self._verify_windows(paths)
        if len(paths) != self.k:
            v.append(f"{len(paths)} paths given, k = {self.k} required")
        seen: dict[Hashable, int] = {}
        for i, p in enumerate(paths):
            if len(p) < 2 or p[0] != self.source or p[-1] != self.target:
                v.append(f"path {i} does not run from {self.source!r} to {self.target!r}")
                continue
            for x in p[1:-1]:
                if x in seen:
                    v.append(f"vertex {x!r} is used by paths {seen[x]} and {i}")
                seen[x] = i
            for a, b in zip(p[:-1], p[1:]):
                if not self.graph.has_edge(a, b):
                    v.append(f"path {i}: no arc {a!r} -> {b!r}")
        if len(paths) > 1 and sum(1 for p in paths if len(p) == 2) > 1:
            v.append("the direct source-target edge is used by more than one path")
        try:
            objective = float(sum(self.vertex_weight(x) for x in seen))
        except (KeyError, IndexError, TypeError):
            objective = None
            v.append("a path uses a vertex that does not exist")
        return Verdict(not v, objective, tuple(v))

    def _verify_windows(self, paths) -> Verdict:
        """Vectorised :meth:`verify` for window instances."""
        W = self.windows
        v: list[str] = []
        if len(paths) != self.k:
            v.append(f"{len(paths)} paths given, k = {self.k} required")
        chains = []
        for i, p in enumerate(paths):
            inner = list(p[1:-1])
            if len(p) < 3 or p[0] != ORIGIN or p[-1] != GOAL:
                v.append(f"path {i} does not run from {ORIGIN!r} through windows to {GOAL!r}")
                continue
            if not all(_is_window(x, W.m) for x in inner):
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
        objective = float(self.window_weights[uniq].sum())
        return Verdict(not v, objective, tuple(v))

    # ------------------------------------------------------------------ certificates
    def infeasibility_certificate(self) -> VertexCut | None:
        """A vertex cut smaller than ``k`` (Menger), or None when ``k`` disjoint paths exist."""
        if self.windows is not None:
            gap = self.windows.coverage_gap(self.k)
            if gap is None:
                return None
            mid = 0.5 * (gap[0] + gap[1])
            return VertexCut(frozenset(int(j) for j in self.windows.covering(mid)), False, gap)
        g = self.graph
        h = nx.DiGraph()
        direct = g.has_edge(self.source, self.target)
        for u in g.nodes:
            if u not in (self.source, self.target):
                h.add_edge((u, "in"), (u, "out"), capacity=1)
        arcs = list(g.edges()) + ([] if g.is_directed() else [(b, a) for a, b in g.edges()])
        for a, b in arcs:
            if (a, b) == (self.source, self.target) or a == self.target or b == self.source or a == b:
                continue
            h.add_edge(a if a == self.source else (a, "out"), b if b == self.target else (b, "in"))
        if self.source not in h or self.target not in h:
            cut_value, cut_nodes = 0, set()
        else:
            cut_value, (reach, _) = nx.minimum_cut(h, self.source, self.target)
            cut_nodes = {u[0] for u in reach if isinstance(u, tuple) and u[1] == "in"
                         and (u[0], "out") not in reach}
        if cut_value + int(direct) >= self.k:
            return None
        return VertexCut(frozenset(cut_nodes), direct)

    def verify_certificate(self, certificate: VertexCut) -> Verdict:
        """Valid when the cut is smaller than ``k`` and removing it separates source from target."""
        v: list[str] = []
        if not isinstance(certificate, VertexCut):
            return Verdict(False, None, (f"not a VertexCut: {certificate!r}",))
        if certificate.size >= self.k:
            v.append(f"cut of size {certificate.size} does not show fewer than k = {self.k} paths")
        if self.windows is not None:
            if certificate.stretch is None:
                v.append("window certificate needs the stretch")
            else:
                mid = 0.5 * (certificate.stretch[0] + certificate.stretch[1])
                if set(self.windows.covering(mid).tolist()) != set(certificate.vertices):
                    v.append("the vertices are not the windows that see the stretch")
        else:
            h = nx.DiGraph(self.graph) if self.graph.is_directed() else nx.Graph(self.graph)
            h.remove_nodes_from(certificate.vertices)
            if certificate.direct_edge and h.has_edge(self.source, self.target):
                h.remove_edge(self.source, self.target)
            if self.source in h and self.target in h and nx.has_path(h, self.source, self.target):
                v.append("source and target are still connected after removing the cut")
        return Verdict(not v, None, tuple(v))

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict:
        """Plain JSON data (see :mod:`formulations.app.serialize`)."""
        if self.windows is not None:
            return {"k": self.k, "length": self.windows.length,
                    "windows": [[_json(l), a, b] for l, a, b in self.windows.tuples()],
                    "weights": self.window_weights.tolist()}
        g = self.graph
        return {"k": self.k, "directed": g.is_directed(), "source": _json(self.source),
                "target": _json(self.target), "weight": self.weight,
                "nodes": [[_json(v), d.get(self.weight, 1.0)] for v, d in g.nodes(data=True)],
                "edges": [[_json(a), _json(b)] for a, b in g.edges()]}

    @classmethod
    def from_dict(cls, data: dict) -> "KDisjointPaths":
        """Inverse of :meth:`to_dict`."""
        if "windows" in data:
            return cls.from_windows([tuple(w) for w in data["windows"]], data["k"], length=data.get("length"),
                                    weights=data.get("weights"))
        g = nx.DiGraph() if data.get("directed", True) else nx.Graph()
        attr = data.get("weight", "weight")
        for v, w in data["nodes"]:
            g.add_node(_unjson(v), **{attr: w})
        g.add_edges_from((_unjson(a), _unjson(b)) for a, b in data["edges"])
        return cls(g, _unjson(data["source"]), _unjson(data["target"]), data["k"], weight=attr)


def _is_window(x, m: int) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool) and 0 <= x < m


def _check_weights(w: np.ndarray, name: str) -> None:
    bad = np.flatnonzero(~np.isfinite(w) | (w < 0))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] = {w[i]} must be finite and non-negative")


def _json(x):
    if isinstance(x, tuple):
        return {"tuple": [_json(y) for y in x]}
    if isinstance(x, (np.integer,)):
        return int(x)
    return x


def _unjson(x):
    if isinstance(x, dict) and "tuple" in x:
        return tuple(_unjson(y) for y in x["tuple"])
    if isinstance(x, list):
        return tuple(_unjson(y) for y in x)
    return x
