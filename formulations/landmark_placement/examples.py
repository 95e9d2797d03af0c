"""The scenes of §VI: sweeping, surveillance with obstacles, random trajectories."""

from __future__ import annotations

import numpy as np

from ..uncertainty import random_goal_trajectory, surveillance_trajectory, sweeping_trajectory
from .model import RobustLandmarkPlacement


# ------------------------------------------------------------------------------------- scenes
def _ceiling_grid(x0, x1, y0, y1, spacing):
    xs = np.arange(x0, x1 + 1e-9, spacing)
    ys = np.arange(y0, y1 + 1e-9, spacing)
    return np.array([(x, y) for y in ys for x in xs])


def sweeping_scene(k: int = 0, epsilon: float = 0.05, spacing: float = 1.0, **kw) -> RobustLandmarkPlacement:
    """The sweeping task of Fig. 3 (left), built to the paper's description: a boustrophedon in an
    obstacle-free 12 m × 10 m area (lanes 2 m apart), landmarks on the ceiling on a ``spacing`` grid.

    Examples
    --------
    >>> sweeping_scene().num_candidates
    143
    """
    tr = sweeping_trajectory()
    V = _ceiling_grid(0, 12, 0, 10, spacing)
    return RobustLandmarkPlacement(tr, V, epsilon, k, mounting="ceiling", name=f"sweeping k={k}", **kw)


def surveillance_obstacles():
    """The two box obstacles of the surveillance scene (14 m × 10 m room)."""
    from shapely.geometry import box

    return (box(2.5, 2.5, 6.0, 7.5), box(8.0, 2.5, 11.5, 7.5))


def surveillance_scene(k: int = 0, epsilon: float = 0.05, spacing: float = 1.0, **kw) -> RobustLandmarkPlacement:
    """The surveillance task of Fig. 3 (right), built to the paper's description: a patrol loop
    around two obstacles in a 14 m × 10 m room, landmarks on the walls (room walls and obstacle
    sides, every ``spacing`` m), line of sight blocked by the obstacles.

    Examples
    --------
    >>> surveillance_scene().mounting
    'wall'
    """
    obstacles = surveillance_obstacles()
    pts = []
    for ob in obstacles + (__import__("shapely.geometry", fromlist=["box"]).box(0, 0, 14, 10),):
        ring = ob.exterior
        n = max(1, int(round(ring.length / spacing)))
        pts += [ring.interpolate(i * ring.length / n).coords[0] for i in range(n)]
    V = np.unique(np.round(np.array(pts), 9), axis=0)
    return RobustLandmarkPlacement(surveillance_trajectory(), V, epsilon, k, obstacles=obstacles, mounting="wall",
                                   name=f"surveillance k={k}", **kw)


def random_trajectory_scene(seed: int, k: int = 0, epsilon: float = 0.05, spacing: float = 1.0,
                            **kw) -> RobustLandmarkPlacement:
    """§VI-B: a trajectory through six random goals in 15 m × 15 m (seeded), ceiling landmarks on a
    ``spacing`` grid.

    Examples
    --------
    >>> random_trajectory_scene(0).num_candidates
    256
    """
    tr = random_goal_trajectory(seed)
    V = _ceiling_grid(0, 15, 0, 15, spacing)
    return RobustLandmarkPlacement(tr, V, epsilon, k, mounting="ceiling", name=f"random seed={seed} k={k}", **kw)


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    if quick:  # a coarse ceiling grid: about a second per method
        return [("landmarks-s0", random_trajectory_scene(0, spacing=3.0))]
    return [(f"landmarks-s{s}", random_trajectory_scene(s, spacing=2.0)) for s in range(2)]
