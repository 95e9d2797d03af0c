"""Landmark placement as (multi-)set cover (seed 001 §V; OR-Library SCP): :class:`SetCoverPlacement`.

* :mod:`.model` — the model and its MILP; :mod:`.methods` — Chvátal's greedy, redundancy removal, local
  search, LP rounding; :mod:`.solution` — the chosen candidates.
"""

from .examples import suite_examples  # noqa: F401
from .model import SetCoverPlacement
from .solution import SetCoverSolution, harmonic_number

__all__ = ["suite_examples", "SetCoverPlacement", "SetCoverSolution", "harmonic_number"]
