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
        if self.coordinates is None:
            ax.set_title("no coordinates to draw")
            return ax
        P = np.asarray(self.coordinates, dtype=float)
        for r, (s, route) in enumerate(zip(self.starts, self.routes)):
            seq = [s, *route] + ([s] if self.closed and route else [])
            ax.plot(P[seq, 0], P[seq, 1], "-o", ms=3, lw=1.2, label=f"robot {r + 1}")
            ax.plot(P[s, 0], P[s, 1], "ks", ms=6)
        ax.set_aspect("equal")
        return ax
