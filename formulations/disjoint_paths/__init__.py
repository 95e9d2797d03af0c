"""k vertex-disjoint paths through visibility windows (seed 000 §3–§6): :class:`KDisjointPaths`.

* :mod:`.model` — the model (a graph, or window intervals along a path);
* :mod:`.formulation` — the window network and the node-split network (min-cost flow);
* :mod:`.methods` — the interval GREEDY (optimal by Theorem 3.1); :mod:`.checks` — window-path checks and
  the vertex-cut certificate; :mod:`.solution` — paths and cuts.
"""

from .examples import suite_examples  # noqa: F401
from .model import KDisjointPaths
from .solution import GOAL, ORIGIN, DisjointPathsSolution, VertexCut

__all__ = ["suite_examples", "KDisjointPaths", "DisjointPathsSolution", "VertexCut", "ORIGIN", "GOAL"]
