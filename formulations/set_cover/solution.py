"""The solution type of set-cover placement and the harmonic number of Chvátal's bound."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


def harmonic_number(d: int) -> float:
    """:math:`H(d) = \\sum_{i=1}^d 1/i` (the greedy's approximation ratio for set cover).

    Examples
    --------
    >>> round(harmonic_number(3), 4)
    1.8333
    """
    return float(np.sum(1.0 / np.arange(1, int(d) + 1))) if d >= 1 else 0.0


@dataclass(frozen=True, eq=False)
class SetCoverSolution:
    """Chosen candidate locations of a :class:`SetCoverPlacement`.

    Attributes
    ----------
    chosen : tuple of int
        Indices of the chosen candidates (sorted).
    candidate_positions, demand_positions : numpy.ndarray or None
        Copied from the model for plotting.
    """
    chosen: tuple[int, ...]
    candidate_positions: np.ndarray | None = None
    demand_positions: np.ndarray | None = None

    def plot(self, ax=None):
        """Draw demand points (blue), candidates (grey dots) and chosen landmarks (red triangles)."""
        import matplotlib.pyplot as plt

        ax = ax if ax is not None else plt.gca()
        if self.demand_positions is not None:
            d = self.demand_positions
            ax.plot(d[:, 0], d[:, 1], ".", color="tab:blue", ms=3, label="demand points")
        if self.candidate_positions is not None:
            c = self.candidate_positions
            ax.plot(c[:, 0], c[:, 1], ".", color="0.6", ms=4, label="candidates")
            ch = c[list(self.chosen)]
            ax.plot(ch[:, 0], ch[:, 1], "^", color="tab:red", ms=8, label="chosen")
        if self.candidate_positions is None and self.demand_positions is None:  # no geometry: the indices
            ch = np.asarray(sorted(self.chosen), dtype=int)
            ax.plot(ch, np.ones(ch.size), "^", color="tab:red", ms=8, label="chosen candidates")
            ax.plot([0, max(ch.max(initial=0), 1)], [0, 0], "-", color="0.6", lw=6, label="candidate indices")
            ax.set_ylim(-0.5, 1.5)
            ax.set_yticks([0, 1])
            ax.set_yticklabels(["all", "chosen"])
            ax.set_xlabel("candidate index (—)")
            ax.set_ylabel("selection (—)")
        else:
            ax.set_aspect("equal")
            ax.set_xlabel("x (m)")
            ax.set_ylabel("y (m)")
        if ax.get_legend_handles_labels()[1]:
            ax.legend(fontsize=8, loc="best", framealpha=0.85)
        cost = getattr(self, "cost", None)
        ax.set_title(f"set cover: {len(self.chosen)} landmarks" + (f", cost {cost:.4g}" if cost is not None else ""))
        return ax
