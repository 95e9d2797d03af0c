"""The cooperative time bound of solve() (solvers.timebound): long geometric stages that take no time
limit of their own stop at the call's soft bound and the call answers NO_SOLUTION in time, with the
wall-clock guard switched off (so nothing outside the process stops it)."""

from __future__ import annotations

import time

import pytest

import formulations as F
from formulations.geometry import PolygonMap
from solvers import Status, solve
from solvers.guard import wall_clock_bound
from solvers.timebound import TimeLimitPassed, check_time, soft_bound, time_bound


def test_nested_bounds_keep_the_earlier_end_and_unwind():
    now = time.perf_counter()
    with time_bound(now + 60.0):
        with time_bound(now - 1.0):
            with pytest.raises(TimeLimitPassed, match="inner"):
                check_time("inner")
        check_time("outer, not passed")  # the inner bound is gone again
        with time_bound(now + 3600.0):  # a later end does not extend the outer one
            with time_bound(None):
                check_time("still the outer end")
    assert soft_bound(10.0) < wall_clock_bound(10.0)


@pytest.mark.parametrize("method", ["cover-tspn", "som-wrp"])
def test_a_watchman_method_whose_geometry_outlasts_the_limit_answers_in_time(method, monkeypatch):
    """d = 0.5 m on a 10 x 6 m room: cover-tspn's geodesic distances among 2,822 samples take about
    13 s, som-wrp's coverage relation about 4 s; at a 1 s limit both stop in their visibility tests."""
    monkeypatch.setenv("NAVOPT_WALL_CLOCK_GUARD", "0")
    p = F.WatchmanRoute(PolygonMap.rectangle(10, 6, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]]), 0.5)
    p.cover_set()  # the mesh is built outside the timed call: the limit is for the stages after it
    t0 = time.perf_counter()
    r = solve(p, method, time_limit=1.0, seed=0)
    wall = time.perf_counter() - t0
    assert r.status is Status.NO_SOLUTION and r.termination == "time_limit", (r.status, r.message)
    assert "passed during the" in r.message and "stopped there without an answer" in r.message, r.message
    assert wall <= wall_clock_bound(1.0), wall
