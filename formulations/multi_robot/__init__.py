"""Multi-robot goal assignment as a multiple TSP (thesis A10): :class:`MultiRobotAssignment`.

* :mod:`.model` — the model (validation, verify, solution);
* :mod:`.compile` — the mTSP tour form and the MILP;
* :mod:`.heuristics` — greedy, iterative, Hungarian rounds, cluster-first mTSP, OR-Tools routing;
* :mod:`.exact` — the subset dynamic programme; :mod:`.search` — the iterated inter-route local search.
"""

from .examples import suite_examples  # noqa: F401
from .model import MultiRobotAssignment
from .solution import SUBSET_DP_LIMIT, TeamRoutes

__all__ = ["suite_examples", "MultiRobotAssignment", "TeamRoutes", "SUBSET_DP_LIMIT"]
