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

import numbers
from dataclasses import dataclass, field
from typing import Any, Hashable, Iterable, Sequence

import networkx as nx
import numpy as np

from solvers import FlowNetwork, LinearProgram, Model, Verdict, flow_to_lp, method

from ..common.validation import as_float_array, check_int
from ..common.windows import WindowIntervals
from . import checks, formulation, methods
from .solution import GOAL, ORIGIN, DisjointPathsSolution, check_weights, from_json_value, to_json_value

__all__ = ["KDisjointPaths"]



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
            ww = np.ones(self.windows.m) if self.window_weights is None else as_float_array("window_weights", self.window_weights)
            if ww.shape != (self.windows.m,):
                raise ValueError(f"window_weights must have {self.windows.m} entries, got shape {ww.shape}")
            check_weights(ww, "window_weights")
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
        for u, d in g.nodes(data=True):
            v = d.get(self.weight, 1.0)
            if isinstance(v, (bool, np.bool_)) or not isinstance(v, (numbers.Real, np.number)):
                raise TypeError(f"weight of node {u!r} = {v!r} is not a number (node attribute {self.weight!r})")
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
        net, decode = self._network()
        if form is FlowNetwork:
            return net, decode
        if form is LinearProgram:
            return flow_to_lp(net), decode
        raise TypeError(f"KDisjointPaths does not compile to {form.__name__}")

    _network = formulation.network
    _window_network = formulation.window_network

    _split_network = formulation.split_network
    _solution_from_chains = methods.solution_from_chains
    _greedy = method("greedy", kind="exact", applies=lambda self: self.is_window_instance and self.is_uniform)(methods.greedy)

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

    _verify_windows = checks.verify_windows
    infeasibility_certificate = checks.infeasibility_certificate

    verify_certificate = checks.verify_certificate

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict:
        """Plain JSON data (see :mod:`formulations.app.serialize`)."""
        if self.windows is not None:
            return {"k": self.k, "length": self.windows.length,
                    "windows": [[to_json_value(l), a, b] for l, a, b in self.windows.tuples()],
                    "weights": self.window_weights.tolist()}
        g = self.graph
        return {"k": self.k, "directed": g.is_directed(), "source": to_json_value(self.source),
                "target": to_json_value(self.target), "weight": self.weight,
                "nodes": [[to_json_value(v), d.get(self.weight, 1.0)] for v, d in g.nodes(data=True)],
                "edges": [[to_json_value(a), to_json_value(b)] for a, b in g.edges()]}

    @classmethod
    def from_dict(cls, data: dict) -> "KDisjointPaths":
        """Inverse of :meth:`to_dict`."""
        if "windows" in data:
            return cls.from_windows([tuple(w) for w in data["windows"]], data["k"], length=data.get("length"),
                                    weights=data.get("weights"))
        g = nx.DiGraph() if data.get("directed", True) else nx.Graph()
        attr = data.get("weight", "weight")
        for v, w in data["nodes"]:
            g.add_node(from_json_value(v), **{attr: w})
        g.add_edges_from((from_json_value(a), from_json_value(b)) for a, b in data["edges"])
        return cls(g, from_json_value(data["source"]), from_json_value(data["target"]), data["k"], weight=attr)

