"""The main job runs, shows its progress and every answer verifies; the demo's own data keeps its
promises (issue 14, items 6 and 7)."""

import pytest

from formulations.app.demo import main
from formulations.common.windows import random_windows


def test_demo_quick_runs_clean(capsys):
    assert main(quick=True, progress=False) == 0
    out = capsys.readouterr().out
    assert "0 errors" in out and "optimal" in out and "infeasible" in out
    assert "[1/2]" in out and "[2/2]" in out  # a line per section as it starts, not silence
    assert "m=30000" in out and "m=30000 k=3" in out
    assert not any("windows m=" in line and " infeasible " in line for line in out.splitlines()), \
        "random_windows promises feasibility for k <= 3"


@pytest.mark.parametrize("m", [10, 50, 300, 3000, 30000])
def test_random_windows_cover_every_point_min_coverage_times(m):
    """``random_windows(30000, seed=30000)`` left a gap at the end of the path (the last backbone tile
    was jittered: rounding made ``offset < length - tile`` true for it): k = 3 was infeasible."""
    seeds = [m] + list(range(60 if m <= 3000 else 8))
    gaps = {s: random_windows(m, seed=s).coverage_gap(3) for s in seeds}
    assert all(g is None for g in gaps.values()), {s: g for s, g in gaps.items() if g is not None}


def test_the_demo_instance_is_feasible_for_k_3():
    from formulations import KDisjointPaths
    from solvers import Status, solve

    r = solve(KDisjointPaths.from_windows(random_windows(30000, seed=30000), 3), "greedy")
    assert r.status is Status.OPTIMAL
