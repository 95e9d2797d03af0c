"""The TSP with neighbourhoods (regions to visit: disks, convex polygons; in the plane or a polygon map),
thesis A3/A4: :class:`TSPN`.

* :mod:`.model` — the model and verify; :mod:`.solution` — the tour type;
* :mod:`.methods` — sampled GTSP, touring refinement, exact branch-and-bound (:mod:`.bnb`), A4's SOM rules;
* :mod:`.reference` — A4's reference; :mod:`.touring` — the touring SOCP helper;
  :mod:`.examples` — A4-style generators.
"""

from ..common.regions import Disk, sample_region
from .examples import (
           a4_goals,
           a4_potholes_2a,
           random_regions_in_map,
           suite_examples,  # noqa: F401
)
from .model import TSPN
from .solution import TSPNTour
from .touring import Stop, TouringResult, touring_points

__all__ = ["suite_examples", "TSPN", "TSPNTour", "Disk", "sample_region", "a4_goals", "a4_potholes_2a", "random_regions_in_map",
           "Stop", "TouringResult", "touring_points"]
