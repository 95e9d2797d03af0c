"""Robust landmark placement (seed 001): :class:`RobustLandmarkPlacement`.

* :mod:`.model` — the model (candidates, the linearised LQG covariance, the robust objective's guarantee);
* :mod:`.objective` — the truncated, k-averaged objective of eqs. (7)–(12);
* :mod:`.methods` — lazy greedy with the Wolsey bound, exact search, random and grid baselines;
* :mod:`.solution` — the chosen set; :mod:`.examples` — the §VI scenes;
* :mod:`.submodularity` — an empirical check of the monotone-submodular property the greedy relies on.
"""

from .examples import (
           random_trajectory_scene,
           suite_examples,  # noqa: F401
           surveillance_obstacles,
           surveillance_scene,
           sweeping_scene,
)
from .model import RobustLandmarkPlacement
from .objective import RobustObjective
from .solution import LandmarkSet, robust_subsets
from .submodularity import SubmodularityReport, submodularity_violations

__all__ = [
    "SubmodularityReport", "submodularity_violations", "suite_examples", "RobustLandmarkPlacement",
    "LandmarkSet", "sweeping_scene", "surveillance_scene", "surveillance_obstacles",
    "random_trajectory_scene", "robust_subsets", "RobustObjective",
]
