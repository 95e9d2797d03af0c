"""The thesis's self-organising maps for the multi-goal TSP in a polygonal domain.

* :func:`sme` — Somhom's SME (``"som"``) and A1's modified SME (``"som-modified"``);
* :func:`coadaptive_net` — Cochrane and Beasley's co-adaptive net (``"coadaptive"``) and A1's
  modified co-adaptive net (``"coadaptive-modified"``);
* :func:`inspection_som` — A2's schema with node creation and deletion (``"som-inspection"``);

all registered as methods of :class:`formulations.MultiGoalTour` and built on the shared ring
machinery of :mod:`formulations.som.ring`.  Every variant takes ``seed`` (same seed, same tour).

References
----------
Faigl 2013, A1 (Information Sciences 2011) §4, Tables 9–10; A2 (Applied Soft Computing 2011)
Algorithm 1 (digest §1.2–1.4, §2, §3).
"""

from .coadaptive import coadaptive_net
from .inspection import inspection_som
from .sme import sme

__all__ = ["sme", "coadaptive_net", "inspection_som"]
