"""Issue 14, item 8: every solution type draws a figure fit for a paper — axis labels with units, a
legend where there is more than one kind of mark, a title with the objective; the watchman coverage
overlay tells covered from uncovered; the k-paths x-label is not clipped."""

from __future__ import annotations

import math
import re

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import pytest  # noqa: E402

from formulations.app.suites import load_suite  # noqa: E402
from solvers import solve  # noqa: E402

#: one fast method per family of the ``models`` suite
FAST = {"MultiGoalTour": "2opt", "KDisjointPaths": "greedy", "LandmarkSelection": "sweep", "RobustLandmarkPlacement": "greedy",
        "SetCoverPlacement": "greedy", "MultiRobotAssignment": "greedy",
        "TSPN": "som-interior", "WatchmanRoute": "decoupled", "ExplorationMission": "greedy"}

#: solutions that do not carry their objective (the model's costs are not copied into them): see the
#: issue-14 report for the constructor change that would let them show it
NO_OBJECTIVE = {"SetCoverSolution", "TeamRoutes", "ExplorationRun"}

UNIT = re.compile(r"\((m|s|m²|steps|cells|%|—|-|arc length, m|position, m|path length, m|[^)]*)\)")


def _solved():
    out, seen = [], set()
    for inst in load_suite("models", quick=True):
        name = type(inst.problem).__name__
        if name in seen or name not in FAST or FAST[name] not in inst.problem.methods():
            continue
        r = solve(inst.problem, FAST[name], seed=0, time_limit=30)
        if r.status.has_solution:
            seen.add(name)
            out.append(pytest.param(r, id=name))
    return out


@pytest.mark.parametrize("result", _solved())
def test_every_solution_plot_has_labels_with_units_a_legend_and_the_objective(result):
    ax = result.solution.plot()
    fig = ax.figure
    try:
        xl, yl, title = ax.get_xlabel(), ax.get_ylabel(), ax.get_title()
        assert xl and UNIT.search(xl), f"x label without a unit: {xl!r}"
        assert yl and UNIT.search(yl), f"y label without a unit: {yl!r}"
        assert title, "no title"
        labelled = [h for h in ax.get_legend_handles_labels()[1] if not h.startswith("_")]
        legend = ax.get_legend()
        assert legend is not None and len(labelled) >= 2, f"no legend over its kinds of mark: {labelled}"
        fig.canvas.draw()
        renderer = fig.canvas.get_renderer()
        box = ax.xaxis.label.get_window_extent(renderer)
        fbox = fig.bbox
        assert box.y0 >= fbox.y0 - 1 and box.x0 >= fbox.x0 - 1 and box.x1 <= fbox.x1 + 1, "x label clipped"
        if type(result.solution).__name__ not in NO_OBJECTIVE:
            value = result.objective
            shown = [float(v) for v in re.findall(r"[-+]?\d+(?:\.\d+)?(?:e[-+]?\d+)?", title.replace(",", ""))]
            assert any(math.isclose(v, value, rel_tol=5e-3, abs_tol=5e-3) for v in shown), \
                f"title {title!r} does not show the objective {value:.6g}"
    finally:
        plt.close(fig)


def test_the_watchman_coverage_overlay_tells_covered_from_uncovered():
    """A route covering only part of the map: the overlay draws the covered and the uncovered area in
    different colours, both in the legend (it was a uniform green)."""
    import numpy as np

    import formulations as F
    from formulations.geometry.polygon_map import two_holes_map

    p = F.WatchmanRoute(two_holes_map(), 3.0)
    r = solve(p, "decoupled", seed=0)
    import dataclasses

    partial = dataclasses.replace(r.solution, polyline=np.asarray(r.solution.polyline)[:2], coverage=None)
    ax = partial.plot()
    try:
        labels = [t.get_text() for t in ax.get_legend().get_texts()]
        assert any("covered" in s and "un" not in s for s in labels), labels
        assert any("uncovered" in s or "not covered" in s for s in labels), labels
    finally:
        plt.close(ax.figure)
