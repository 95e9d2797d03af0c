"""The solution and certificate types of k vertex-disjoint paths, and the helpers of their JSON form."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Hashable

import networkx as nx
import numpy as np

from ..common.windows import Schedule

#: the source and target nodes of a window instance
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
            ax.plot([], [], color=cmap(i % 10), lw=3, label=f"path {i + 1}")
        inner = len({v for p in self.paths for v in p[1:-1]})
        ax.set_title(f"{len(self.paths)} vertex-disjoint paths, {inner} inner vertices")
        ax.set_xlabel("layout x (—)")
        ax.set_ylabel("layout y (—)")
        ax.legend(fontsize=8)
        return ax


def is_window(x, m: int) -> bool:
    return isinstance(x, (int, np.integer)) and not isinstance(x, bool) and 0 <= x < m


def check_weights(w: np.ndarray, name: str) -> None:
    bad = np.flatnonzero(~np.isfinite(w) | (w < 0))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{i}] = {w[i]} must be finite and non-negative")


def to_json_value(x):
    if isinstance(x, tuple):
        return {"tuple": [to_json_value(y) for y in x]}
    if isinstance(x, (np.integer,)):
        return int(x)
    return x


def from_json_value(x):
    if isinstance(x, dict) and "tuple" in x:
        return tuple(from_json_value(y) for y in x["tuple"])
    if isinstance(x, list):
        return tuple(from_json_value(y) for y in x)
    return x
