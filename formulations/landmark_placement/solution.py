"""The solution type of robust landmark placement and the subsets removed by the robust objective."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..uncertainty import Trajectory, confidence_ellipse

#: numerical tolerance of the trace comparisons
TOLERANCE = 1e-9


def robust_subsets(chosen: Sequence[int], k: int):
    """Every ``A \\ B`` for ``B ⊆ A`` with ``|B| ≤ k`` (as sorted tuples), ``B = ∅`` first.

    Examples
    --------
    >>> robust_subsets([1, 2, 3], 1)
    [(1, 2, 3), (2, 3), (1, 3), (1, 2)]
    """
    chosen = tuple(sorted(int(j) for j in chosen))
    out = []
    for r in range(0, min(k, len(chosen)) + 1):
        for B in itertools.combinations(chosen, r):
            out.append(tuple(j for j in chosen if j not in B))
    return out


@dataclass(frozen=True, eq=False)
class LandmarkSet:
    """A chosen landmark set with what is needed to draw it.

    Attributes
    ----------
    chosen : tuple of int
        Indices into the model's candidates (sorted).
    positions : numpy.ndarray, shape (len(chosen), 2)
    candidates : numpy.ndarray
        All candidate locations (red dots of Fig. 3).
    trajectory : Trajectory
    covariances : numpy.ndarray, shape (T, 3, 3) or None
        :math:`\\hat S_t` with every chosen landmark observed (for the 99 % ellipses).
    obstacles : tuple
    """
    chosen: tuple[int, ...]
    positions: np.ndarray
    candidates: np.ndarray | None = None
    trajectory: Trajectory | None = None
    covariances: np.ndarray | None = None
    obstacles: tuple = ()

    def __len__(self) -> int:
        return len(self.chosen)

    def plot(self, ax=None, ellipses: int = 25, highlight: Sequence[int] = (), probability: float = 0.99):
        """Trajectory (blue), candidates (red dots), chosen landmarks (red triangles), ``highlight``
        (pink) and the ``probability`` a-priori confidence ellipses at ``ellipses`` evenly spaced steps,
        as in the paper's Fig. 3."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import Polygon as MplPolygon

        ax = ax if ax is not None else plt.gca()
        for ob in self.obstacles:
            xy = np.asarray(ob.exterior.coords) if hasattr(ob, "exterior") else np.asarray(ob)
            ax.add_patch(MplPolygon(xy, closed=True, color="0.75"))
        if self.trajectory is not None:
            self.trajectory.plot(ax)
            if self.covariances is not None and ellipses:
                idx = np.linspace(0, self.trajectory.num_steps - 1, ellipses).astype(int)
                for t in idx:
                    e = confidence_ellipse(self.covariances[t][:2, :2], probability) + self.trajectory.states[t, :2]
                    ax.fill(e[:, 0], e[:, 1], color="tab:blue", alpha=0.25, lw=0)
        if self.candidates is not None:
            ax.plot(self.candidates[:, 0], self.candidates[:, 1], ".", color="tab:red", ms=2, label="candidates")
        if len(self.chosen):
            ax.plot(self.positions[:, 0], self.positions[:, 1], "^", color="tab:red", ms=8, label="chosen landmarks")
        hl = [i for i, j in enumerate(self.chosen) if j in set(highlight)]
        if hl:
            ax.plot(self.positions[hl, 0], self.positions[hl, 1], "^", color="hotpink", ms=10, label="highlighted")
        if self.trajectory is not None:
            ax.plot([], [], color="tab:blue", label="trajectory")
            if self.covariances is not None and ellipses:
                ax.fill([], [], color="tab:blue", alpha=0.25, label=f"{probability:.0%} confidence ellipses")
        ax.set_aspect("equal")
        ax.set_xlabel("x (m)")
        ax.set_ylabel("y (m)")
        ax.legend(fontsize=8, loc="best", framealpha=0.85)
        ax.set_title(f"robust placement: {len(self.chosen)} landmarks")
        return ax
