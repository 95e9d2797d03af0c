"""Landmark selection for path execution (seed 000): :class:`LandmarkSelection`.

* :mod:`.model` — the model (windows of landmark visibility along a path, ``k`` landmarks in view);
* :mod:`.formulation` — the §6 flow network; :mod:`.sweep` — the §4 weighted sweeps;
* :mod:`.combination` — the §5 combination shortest path; :mod:`.undesirability` — bearing DOP;
* :mod:`.solution` — schedules and coverage gaps; :mod:`.examples` — the §7 example.
"""

from .combination import CombinationResult, combination_shortest_path
from .examples import (
           FIG1_OBSTACLES,
           FIG1_PATH,
           FIG6_LANDMARKS,
           paper_example,
           suite_examples,  # noqa: F401
)
from .model import LandmarkSelection
from .solution import CoverageGap, LandmarkSchedule
from .sweep import sweep_schedule
from .undesirability import bearing_dilution_of_precision

__all__ = ["suite_examples", "LandmarkSelection", "LandmarkSchedule", "CoverageGap", "bearing_dilution_of_precision", "paper_example", "FIG6_LANDMARKS", "FIG1_PATH", "FIG1_OBSTACLES",
           "sweep_schedule", "combination_shortest_path", "CombinationResult"]
