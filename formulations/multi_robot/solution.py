"""The solution type of a multi-robot assignment (one route per robot) and the family's constants."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: the exact subset dynamic programme takes snapshots of at most this many goals
SUBSET_DP_LIMIT = 13


OBJECTIVES = ("minmax", "minsum")


@dataclass(frozen=True)
class TeamRoutes:
    """One route of goal nodes per robot.

    Attributes
    ----------
    routes : tuple of tuple of int
        ``routes[r]`` is the ordered goal nodes of robot ``r`` (may be empty).
    starts : tuple of int
        The start node of each robot.
    closed : bool
        True when routes return to their start.
    coordinates : ndarray, optional
        Node coordinates, for plotting.
    """
    routes: tuple
    starts: tuple
    closed: bool = False
    coordinates: np.ndarray | None = None

    @property
    def first_goals(self) -> tuple:
        """The goal each robot heads to now (``None`` for an empty route): the assignment."""
        return tuple(r[0] if r else None for r in self.routes)

    def plot(self, ax=None):
        """Draw the routes (needs coordinates); returns the axes."""
        import matplotlib.pyplot as plt

        ax = ax or plt.gca()
        if self.coordinates is None:  # no geometry: each robot's visiting order, one row per robot
            for r, (s, route) in enumerate(zip(self.starts, self.routes)):
                seq = [s, *route]
                ax.plot(range(len(seq)), [r] * len(seq), "-o", ms=4, lw=1.2, label=f"robot {r + 1}")
                ax.plot(0, r, "ks", ms=6, label="robot start" if r == 0 else None)
                for i, g in enumerate(seq):
                    ax.annotate(str(g), (i, r), textcoords="offset points", xytext=(0, 6), ha="center", fontsize=7)
            ax.set_yticks(range(len(self.routes)))
            ax.set_yticklabels([f"robot {r + 1}" for r in range(len(self.routes))])
            ax.set_xlabel("visit (order along the route, —)")
            ax.set_ylabel("robot (—)")
            ax.legend(fontsize=8, loc="best", framealpha=0.85)
            ax.set_title(f"{len(self.routes)} robots, {sum(len(r) for r in self.routes)} goals "
                         "(no coordinates: visiting orders)")
            return ax
        P = np.asarray(self.coordinates, dtype=float)
        lengths = []
        for r, (s, route) in enumerate(zip(self.starts, self.routes)):
            seq = [s, *route] + ([s] if self.closed and route else [])
            ax.plot(P[seq, 0], P[seq, 1], "-o", ms=3, lw=1.2, label=f"robot {r + 1}")
            ax.plot(P[s, 0], P[s, 1], "ks", ms=6, label="robot start" if r == 0 else None)
            lengths.append(float(np.linalg.norm(np.diff(P[seq], axis=0), axis=1).sum()) if len(seq) > 1 else 0.0)
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(fontsize=8, loc="best", framealpha=0.85)
        ax.set_title(f"{len(self.routes)} robots: longest route {max(lengths, default=0.0):.4g} m, "
                     f"total {sum(lengths):.4g} m (drawn straight)")
        return ax
