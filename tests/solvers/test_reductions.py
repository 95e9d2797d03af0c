"""Every bridge of :mod:`solvers.reductions`: the form it produces, compared as text with a golden file
(``tests/solvers/golden/``), and ``invert`` mapping an optimal solution of the new form back to an
optimal solution of the original one.  Regenerate a golden file only after reading its diff:
``NAVOPT_REGOLD=1 pytest tests/solvers/test_reductions.py``.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from solvers import FlowNetwork, TourProblem, solve
from solvers.reductions import REDUCTIONS, closed_tour, flow_lp, mtz, noon_bean

GOLDEN = Path(__file__).parent / "golden"


def tour_text(tp: TourProblem) -> str:
    """A readable text of a tour form: its flags, fixed edges and matrix."""
    head = (f"TourProblem n={tp.n} closed={tp.closed} start={tp.start} end={tp.end} salesmen={tp.salesmen} "
            f"fixed_edges={tuple(tp.fixed_edges or ())}")
    rows = [" ".join(f"{v:g}" for v in row) for row in np.asarray(tp.distances)]
    return "\n".join([head, *rows])


def check_golden(name: str, text: str) -> None:
    path = GOLDEN / name
    if os.environ.get("NAVOPT_REGOLD"):
        path.write_text(text.strip() + "\n")
    assert text.strip() == path.read_text().strip(), f"{name} changed:\n{text}"


FLOW = FlowNetwork(3, tail=[0, 0, 1], head=[1, 2, 2], capacity=[1, 1, 1], weight=[1, 5, 1], supply=[2, 0, -2])
OPEN = TourProblem([[0, 1, 5], [1, 0, 1], [5, 1, 0]], closed=False, start=2)
ASYM_OPEN = TourProblem([[0, 1, 4], [2, 0, 1], [3, 5, 0]], closed=False, start=0, end=2)
GTSP = TourProblem(np.array([[0, 1, 4, 6], [1, 0, 3, 2], [4, 3, 0, 5], [6, 2, 5, 0]], float),
                   clusters=[np.array([0, 1]), np.array([2]), np.array([3])])


def test_every_reduction_is_listed_and_has_apply():
    assert {name for name, *_ in REDUCTIONS} == {"flow_lp", "closed_tour", "mtz", "noon_bean", "covering_gtsp"}
    for _, _, _, module in REDUCTIONS:
        assert callable(module.apply)


def test_flow_to_lp_golden_and_invert():
    lp, invert = flow_lp.apply(FLOW)
    check_golden("flow_lp.lp", lp.to_lp_text())
    x = solve(lp, "highs").solution
    assert FLOW.objective(invert(x)) == pytest.approx(solve(FLOW, "ssp").objective)


def test_open_to_closed_golden_and_invert():
    closed, invert = closed_tour.apply(OPEN)
    check_golden("closed_tour_symmetric.txt", tour_text(closed))
    order = invert(solve(closed, "highs-bc").solution)
    assert OPEN.length(order) == pytest.approx(solve(OPEN, "highs-bc").objective)
    closed2, invert2 = closed_tour.apply(ASYM_OPEN)
    check_golden("closed_tour_asymmetric.txt", tour_text(closed2))
    order2 = invert2(solve(closed2, "highs-bc").solution)
    assert not ASYM_OPEN.violations(order2)
    assert ASYM_OPEN.length(order2) == pytest.approx(solve(ASYM_OPEN, "mtz").objective)


def test_mtz_golden_and_invert():
    tp = TourProblem([[0, 1, 2], [1, 0, 1], [2, 1, 0]])
    lp, invert = mtz.apply(tp)
    check_golden("mtz_3.lp", lp.to_lp_text())
    order = invert(solve(lp, "highs").solution)
    assert tp.length(order) == pytest.approx(solve(tp, "highs-bc").objective)


def test_noon_bean_golden_and_invert():
    atsp, invert = noon_bean.apply(GTSP)
    check_golden("noon_bean.txt", tour_text(atsp))
    order = invert(solve(atsp, "highs-bc").solution)
    assert GTSP.length(order) == pytest.approx(solve(GTSP, "gtsp").objective)
