"""No method hangs on degenerate but valid input (issue 13 item 5): goals on obstacle vertices and
on the border, visibility ranges at the smallest accepted value or astronomically large, disks of
radius 1e-9 or 1e9.  Every call runs in compare()'s isolated worker under a wall-clock guard
(``time_limit`` × 1.1 + grace, then SIGKILL), and inside it under solve()'s own bound (solvers.guard,
``time_limit`` × 1.1 + 1 s); a run that either had to stop is a hang: the method ignored its limit."""

from __future__ import annotations

import math
import time

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import formulations as F
from formulations.geometry import PolygonMap
from solvers import compare

from ..conftest import QUICK

LIMIT = 2.0
GRACE = 20.0  # generous: the guard is for hangs, not for the time-limit contract (issue 14 item 5)


def _no_hang(problem, methods, name):
    t = time.perf_counter()
    df = compare({name: problem}, methods, time_limit=LIMIT, grace=GRACE, executor="local", workers=1,
                 progress=False)
    wall = time.perf_counter() - t
    killed = df[df.message.fillna("").str.contains("killed|did not finish|hung|wall-clock bound", case=False)]
    assert killed.empty, f"{name}: hung: {killed[['method', 'status', 'message']].to_dict('records')}"
    assert set(df.status.str.lower()) <= {"optimal", "feasible", "infeasible", "no_solution", "skipped",
                                          "error"}, df.status.tolist()
    errors = df[(df.status.str.lower() == "error")
                & ~df.message.fillna("").str.contains("too large for this method")]  # a clear early refusal is fine
    assert errors.empty, f"{name}: {errors[['method', 'message']].to_dict('records')}"
    return wall


ROOM = PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])
CORNERS = [(4, 2), (6, 2), (6, 8), (4, 8), (0, 0), (10, 0), (10, 10), (0, 10)]


@settings(max_examples=2 if QUICK else 10, deadline=None, suppress_health_check=list(HealthCheck))
@given(pick=st.lists(st.integers(0, len(CORNERS) - 1), min_size=2, max_size=6, unique=True),
       extra=st.lists(st.tuples(st.floats(0, 10), st.floats(0, 10)), max_size=3))
def test_multigoal_goals_on_obstacle_vertices_do_not_hang(pick, extra):
    goals = [CORNERS[i] for i in pick] + [e for e in extra]
    try:
        p = F.MultiGoalTour(ROOM, goals)
    except ValueError:
        return  # an extra point inside the obstacle, or a repeated point: refused with a message
    _no_hang(p, ["2opt", "som", "highs-bc"], "multigoal-corners")


@pytest.mark.parametrize("radius", [1e-9, 1e9])  # 1e9: gtsp refuses 1.6e10 samples before allocating them
def test_tspn_degenerate_disks_do_not_hang(radius):
    rng = np.random.default_rng(0)
    regions = [F.Disk(tuple(c), radius) for c in rng.random((6, 2)) * 10]
    _no_hang(F.TSPN(None, regions), ["gtsp", "som-interior", "touring"], f"tspn-r{radius:g}")


WATCHMAN_RANGES = [pytest.param(1e155, id="1e155"), pytest.param(math.inf, id="inf"),
                   pytest.param(1e3, id="1e3"),
                   # 0.5: a 1,500-triangle mesh, whose geodesic distances alone take cover-tspn 13 s; the
                   # visibility tests stop at the call's time bound (solvers.timebound): NO_SOLUTION in time
                   pytest.param(0.5, id="0.5")]


@pytest.mark.parametrize("d", WATCHMAN_RANGES)
def test_watchman_extreme_ranges_do_not_hang(d):
    p = F.WatchmanRoute(PolygonMap.rectangle(10, 6, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]]), d)
    full = not QUICK or d == 0.5  # 0.5: the case whose geometry outlasts the limit (a few seconds)
    _no_hang(p, ["decoupled", "cover-tspn", "som-wrp"] if full else ["decoupled"], f"watchman-d{d:g}")
