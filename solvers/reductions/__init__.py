"""Bridges between forms, each written once: ``apply(form) -> (new_form, invert)``.

``invert`` maps a raw solution of the new form back to a raw solution of the original one.

============================  =========================================  ===============================
module                        bridge                                     used by
============================  =========================================  ===============================
:mod:`.flow_lp`               FlowNetwork → LinearProgram                ``solve(flow, "<LP back-end>")``
:mod:`.closed_tour`           open / fixed-end TourProblem → closed one  ``highs-bc``, ``lkh``, 2-opt
:mod:`.mtz`                   TourProblem → MTZ MILP (LinearProgram)     ``mtz``, ``mtz:<LP back-end>``
:mod:`.noon_bean`             GTSP TourProblem → asymmetric TSP          ``gtsp-lkh``
:mod:`.covering_gtsp`         CoveringTourProblem (partition) → GTSP     tests, benchmarks (anchor)
============================  =========================================  ===============================

Each has a golden-text test in ``tests/solvers/test_reductions.py`` (``covering_gtsp``'s is in
``tests/solvers/test_covering_tour.py``).
"""

from . import closed_tour, covering_gtsp, flow_lp, mtz, noon_bean
from .closed_tour import ClosedReduction, reduce_to_closed, to_reduced_order
from .flow_lp import flow_to_lp
from .mtz import tour_problem_to_mtz
from .noon_bean import noon_bean_matrix

#: every bridge: (name, source form, target form, module)
REDUCTIONS = (
    ("flow_lp", "FlowNetwork", "LinearProgram", flow_lp),
    ("closed_tour", "TourProblem (open, fixed ends)", "TourProblem (closed)", closed_tour),
    ("mtz", "TourProblem", "LinearProgram (MILP)", mtz),
    ("noon_bean", "TourProblem (GTSP)", "TourProblem (ATSP)", noon_bean),
    ("covering_gtsp", "CoveringTourProblem (groups partition the nodes)", "TourProblem (GTSP)", covering_gtsp),
)

__all__ = ["ClosedReduction", "reduce_to_closed", "to_reduced_order", "flow_to_lp", "tour_problem_to_mtz",
           "noon_bean_matrix", "REDUCTIONS", "closed_tour", "covering_gtsp", "flow_lp", "mtz",
           "noon_bean"]
