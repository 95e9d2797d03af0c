"""Solution types of the localization family: the localizing decision tree (Def. 2.2) and its runs.

Every type draws itself (``plot(ax=None)``): the map with the hypotheses and the travelled paths, and
the decision tree with its RS-edge weights.

References
----------
Dudek, Romanik, Whitesides 1998, Def. 2.1–2.3.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..common.polylines import polyline_length
from ..geometry.polygon_map import PolygonMap

__all__ = ["TreeNode", "LocalizingDecisionTree", "VerificationTour"]


@dataclass
class TreeNode:
    """An R-node (its hypothesis set) with the S-node below it (probe position and the RS-edge path).

    Attributes
    ----------
    hypotheses : tuple of int
        The hypotheses ``H'`` not yet ruled out (indices into ``H``).
    probe : ndarray (2,) or None
        Where the robot senses next (robot frame); None at a leaf (``|H'| = 1``).
    path : ndarray (m, 2) or None
        The RS-edge path from the robot's current position to ``probe`` (robot frame).
    home : ndarray (m, 2) or None
        A path from ``probe`` back to the origin (used when the run must return).
    children : tuple of int
        Child R-nodes (one per outcome of the probe).
    """
    hypotheses: tuple
    probe: np.ndarray | None = None
    path: np.ndarray | None = None
    home: np.ndarray | None = None
    children: tuple = ()

    @property
    def weight(self) -> float:
        """Length of the RS-edge path (0 at a leaf)."""
        return 0.0 if self.path is None else polyline_length(self.path)


@dataclass
class LocalizingDecisionTree:
    """A localizing decision tree (Def. 2.2) for the hypotheses ``H`` of a localization model.

    Attributes
    ----------
    nodes : list of TreeNode
        ``nodes[0]`` is the root (``H``).
    hypotheses : ndarray, shape (k, 2)
        ``H`` in map coordinates.
    true_index : int
        Which hypothesis is the robot's true start.
    strategy : str
        The method that built the tree.
    map : PolygonMap
        ``P`` (for plotting).
    metrics : dict
        Measured numbers (travel against ``d``, bounds) filled in by the method.
    """
    nodes: list
    hypotheses: np.ndarray
    true_index: int
    strategy: str
    map: PolygonMap | None = None
    metrics: dict = field(default_factory=dict)

    @property
    def k(self) -> int:
        return len(self.hypotheses)

    def route(self, t: int) -> list[int]:
        """Node ids from the root to the leaf of hypothesis ``t`` (following the child that holds ``t``)."""
        out = [0]
        while self.nodes[out[-1]].children:
            nxt = [c for c in self.nodes[out[-1]].children if t in self.nodes[c].hypotheses]
            if len(nxt) != 1:
                raise ValueError(f"hypothesis {t} is in {len(nxt)} children of node {out[-1]}")
            out.append(nxt[0])
        return out

    def path_weight(self, t: int) -> float:
        """Weight of the root-to-leaf path of hypothesis ``t`` (Def. 2.3; no final return)."""
        return float(sum(self.nodes[n].weight for n in self.route(t)))

    def round_trip(self, t: int) -> float:
        """Travel of hypothesis ``t`` including the return to the origin after the last probe."""
        route = self.route(t)
        last = [n for n in route if self.nodes[n].probe is not None]
        back = 0.0 if not last or self.nodes[last[-1]].home is None else polyline_length(self.nodes[last[-1]].home)
        return self.path_weight(t) + back

    @property
    def weighted_height(self) -> float:
        """Maximum root-to-leaf weight (Def. 2.3)."""
        return max(self.path_weight(t) for t in range(self.k))

    def polyline(self, t: int, *, home: bool = False) -> np.ndarray:
        """The path travelled when ``t`` is true, in map coordinates."""
        pieces = [self.nodes[n].path for n in self.route(t) if self.nodes[n].path is not None]
        if home and pieces:
            last = [n for n in self.route(t) if self.nodes[n].probe is not None][-1]
            if self.nodes[last].home is not None:
                pieces.append(self.nodes[last].home)
        if not pieces:
            return self.hypotheses[t][None].copy()
        return np.vstack(pieces) + self.hypotheses[t]

    def depth(self) -> int:
        """Number of probes on the longest root-to-leaf path."""
        return max(len(self.route(t)) - 1 for t in range(self.k))

    def plot(self, ax=None, *, hypothesis: int | None = None):
        """Draw the map, ``H`` and the path travelled for each hypothesis (or only ``hypothesis``)."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        if self.map is not None:
            self.map.plot(ax)
        ts = range(self.k) if hypothesis is None else [hypothesis]
        for t in ts:
            line = self.polyline(t)
            ax.plot(line[:, 0], line[:, 1], "-", color=f"C{t % 10}", lw=1.5,
                    label=f"p{t + 1} true: {self.path_weight(t):.3g} m")
        H = self.hypotheses
        ax.plot(H[:, 0], H[:, 1], "ko", ms=5, label="H")
        ax.plot(*H[self.true_index], "r*", ms=12, label="true start")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
        ax.set_title(f"{self.strategy}: weighted height {self.weighted_height:.4g} m (k = {self.k})")
        ax.legend(fontsize=7, loc="best")
        return ax

    def plot_tree(self, ax=None):
        """Draw the tree: R-nodes labelled by their hypothesis sets, RS-edges by their weights in metres."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        pos: dict[int, tuple[float, float]] = {}
        leaves = [0]

        def place(n, depth):
            ch = self.nodes[n].children
            if not ch:
                pos[n] = (leaves[0], -depth)
                leaves[0] += 1
                return pos[n][0]
            xs = [place(c, depth + 1) for c in ch]
            pos[n] = (float(np.mean(xs)), -depth)
            return pos[n][0]

        place(0, 0)
        for n, node in enumerate(self.nodes):
            for c in node.children:
                ax.plot([pos[n][0], pos[c][0]], [pos[n][1], pos[c][1]], "-", color="0.5", lw=1)
            if node.children:
                ax.annotate(f"{node.weight:.3g} m", pos[n], textcoords="offset points", xytext=(4, -12), fontsize=7,
                            color="C3")
            label = "{" + ",".join(f"p{h + 1}" for h in node.hypotheses) + "}"
            ax.text(*pos[n], label, ha="center", va="bottom", fontsize=8,
                    bbox=dict(boxstyle="round", fc="w", ec="C0" if node.children else "C2"))
        ax.plot([], [], "s", mfc="w", mec="C0", label="R-node with a probe")
        ax.plot([], [], "s", mfc="w", mec="C2", label="leaf (localized)")
        ax.set_xlabel("leaf order")
        ax.set_ylabel("probe depth (probes)")
        ax.set_title(f"{self.strategy} decision tree: weighted height {self.weighted_height:.4g} m")
        ax.legend(fontsize=7, loc="lower right")
        return ax


@dataclass
class VerificationTour:
    """An optimal verification tour (Def. 2.1) for one hypothesis as the truth (robot frame).

    Attributes
    ----------
    hypothesis : int
    points : ndarray (m, 2)
        The probe points visited in order (the origin excluded).
    polyline : ndarray (l, 2)
        The closed path from the origin through the points and back (robot frame).
    length : float
    covers : tuple of tuple of int
        For each visited point, the hypotheses it rules out.
    method : str
    """
    hypothesis: int
    points: np.ndarray
    polyline: np.ndarray
    length: float
    covers: tuple
    method: str

    def plot(self, ax=None, *, offset=(0.0, 0.0), map: PolygonMap | None = None):
        """Draw the tour (shifted by ``offset``, e.g. the hypothesis, into map coordinates)."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        if map is not None:
            map.plot(ax)
        line = self.polyline + np.asarray(offset)
        ax.plot(line[:, 0], line[:, 1], "-", color="C1", label=f"verification tour {self.length:.4g} m")
        if len(self.points):
            p = self.points + np.asarray(offset)
            ax.plot(p[:, 0], p[:, 1], "C1s", ms=5, label="probes")
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        ax.set_aspect("equal")
        ax.set_title(f"optimal verification tour of p{self.hypothesis + 1}: d = {self.length:.4g} m ({self.method})")
        ax.legend(fontsize=7)
        return ax
