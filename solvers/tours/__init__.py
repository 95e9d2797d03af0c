"""Shared tour machinery, written once for every tour back-end and every tour-building model.

* :mod:`~solvers.tours.construction`: nearest neighbour, the fixed-edge penalty matrix;
* :mod:`~solvers.tours.local_search`: 2-opt, Or-opt (numpy-vectorised over the second move index, valid
  for asymmetric matrices), :func:`polish` for any :class:`~solvers.forms.TourProblem`;
* :mod:`~solvers.tours.routes`: inter-route moves for several routes (relocate, exchange, 2-opt*);
* :mod:`~solvers.tours.cuts`: tours from edge sets, subtour and blossom separation;
* :mod:`~solvers.tours.blossoms`: exact blossom separation (Padberg–Rao on a Gomory–Hu tree);
* :mod:`~solvers.tours.combs`: comb heuristics and segment subtour cuts;
* :mod:`~solvers.tours.shrink`: combs from blossoms of the support with tight sets shrunk;
* :mod:`~solvers.tours.tighten`: new violated cuts from nearly tight ones (single-node moves);
* :mod:`~solvers.tours.flows`: repeated minimum cuts on one graph (OR-Tools or SciPy), Gomory–Hu trees;
* :mod:`~solvers.tours.gtsp`: cluster-order helpers of the generalised TSP.

The bridges between tour forms (open → closed, tour → MTZ MILP, GTSP → TSP) are in
:mod:`solvers.reductions`.
"""

from .construction import fixed_edge_penalty, nearest_neighbour_tour
from .cuts import (
                   edge_components,
                   stoer_wagner_phase_cuts,
                   tour_edges,
                   tour_from_edges,
                   violated_blossoms,
                   violated_blossoms_by_threshold,
                   violated_subtours,
)
from .local_search import local_search, or_opt, polish, two_opt

__all__ = ["fixed_edge_penalty", "nearest_neighbour_tour", "edge_components", "stoer_wagner_phase_cuts",
           "tour_edges", "tour_from_edges", "violated_blossoms", "violated_blossoms_by_threshold",
           "violated_subtours", "local_search", "or_opt", "polish", "two_opt"]
