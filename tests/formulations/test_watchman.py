"""WatchmanRoute (A2's d-WRP): every method's route verifies (full coverage measured with shapely),
broken routes fail verify, degenerate routes, seeds, JSON round trip, bad input."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely

import formulations as F
from formulations.geometry.polygon_map import PolygonMap
from formulations.app.serialize import model_from_json, model_to_json
from formulations.watchman import WatchmanRoute, WatchmanTour
from solvers import Status
from tests.conftest import QUICK

METHODS = ["decoupled", "cover-tspn", "som-wrp"]


def two_holes() -> PolygonMap:
    return PolygonMap.rectangle(10, 6, holes=[[(3, 2), (4, 2), (4, 4), (3, 4)], [(6, 2), (7, 2), (7, 4), (6, 4)]])


@pytest.fixture(scope="module")
def small():
    return {d: WatchmanRoute(two_holes(), d) for d in (math.inf, 4.0)}


@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("d", [math.inf, 4.0])
def test_every_method_covers_the_small_map(small, method, d):
    p = small[d]
    r = p.solve(method, seed=3)
    assert r.status is Status.FEASIBLE
    assert r.verdict.feasible and r.verdict.violations == ()
    assert r.objective == pytest.approx(r.solution.length)
    poly = r.solution.polyline
    assert len(poly) == 1 or np.allclose(poly[0], poly[-1])
    assert p.map.polyline_free(poly)
    # the heuristics give no bound of the watchman route: the TSP bound is not one
    assert r.bound is None
    uncovered, _ = p.uncovered_region(poly)
    assert uncovered.area <= p.coverage_tolerance * p.map.area


def test_decoupled_reports_the_tsp_status_and_gap(small):
    r = small[4.0].solve("decoupled")
    assert "TSP by highs-bc OPTIMAL" in r.message and "TSP gap 0 %" in r.message
    assert "not for the watchman route" in r.message
    assert r.raw.status is Status.OPTIMAL          # the exact TSP through the sensing locations
    assert r.raw.objective <= r.objective + 1e-9   # patching can only add detours


def test_route_that_misses_a_room_fails_verify():
    m = PolygonMap.rectangle(10, 4, holes=[[(4, 1.5), (9, 1.5), (9, 2.0), (4, 2.0)]])
    p = WatchmanRoute(m, math.inf)
    # from the left end the whole corridor is visible, but not the far right ends behind the wall
    v = p.verify(WatchmanTour(np.array([[1.0, 1.75]])))
    assert not v.feasible and "uncovered area" in v.violations[0]
    # a real route verifies; cutting it down to its first vertex does not
    r = p.solve("decoupled")
    assert r.verdict.feasible
    cut = r.solution.polyline[:1]
    assert not p.verify(WatchmanTour(cut)).feasible
    # a route going round the wall sees everything
    loop = np.array([[2, 1], [9.5, 1], [9.5, 3], [2, 3], [2, 1]], dtype=float)
    assert p.verify(WatchmanTour(loop)).feasible


def test_finite_range_needs_more_than_a_point():
    m = PolygonMap.rectangle(8, 2)
    assert WatchmanRoute(m, math.inf).verify(WatchmanTour(np.array([[4.0, 1.0]]))).feasible
    v = WatchmanRoute(m, 2.0).verify(WatchmanTour(np.array([[4.0, 1.0]])))
    assert not v.feasible
    line = np.array([[1.0, 1.0], [7.0, 1.0], [1.0, 1.0]])
    assert WatchmanRoute(m, 2.0).verify(WatchmanTour(line)).feasible


def test_convex_map_with_infinite_range_is_a_single_point():
    p = WatchmanRoute(PolygonMap.rectangle(5, 3), math.inf)
    r = p.solve("decoupled")
    assert r.verdict.feasible and r.objective == 0.0 and len(r.solution.polyline) == 1
    r = p.solve("cover-tspn")
    assert r.verdict.feasible and r.objective == 0.0
    r = p.solve("som-wrp", seed=0)   # the SOM's ring need not shrink to a point, but it verifies
    assert r.verdict.feasible


def test_broken_polylines_fail_verify(small):
    p = small[math.inf]
    open_route = np.array([[1.0, 1.0], [9.0, 1.0], [9.0, 5.0]])
    v = p.verify(WatchmanTour(open_route))
    assert not v.feasible and "not closed" in v.violations[0]
    through_hole = np.array([[1.0, 3.0], [9.0, 3.0], [1.0, 3.0]])
    v = p.verify(WatchmanTour(through_hole))
    assert not v.feasible and "free space" in v.violations[0]
    v = p.verify(WatchmanTour(np.array([[np.nan, 1.0]])))
    assert not v.feasible


def test_start_is_the_first_point_of_every_route():
    p = WatchmanRoute(two_holes(), 4.0, start=(0.5, 0.5))
    for method in METHODS:
        r = p.solve(method, seed=1)
        assert r.verdict.feasible, method
        assert np.allclose(r.solution.polyline[0], (0.5, 0.5)), method
    v = p.verify(WatchmanTour(np.array([[1.0, 1.0], [9.0, 1.0], [1.0, 1.0]])))
    assert not v.feasible and any("start" in s for s in v.violations)


@pytest.mark.parametrize("method", ["som-wrp", "cover-tspn"])
def test_same_seed_same_route(small, method):
    p = small[4.0]
    a = p.solve(method, seed=7).solution.polyline
    b = p.solve(method, seed=7).solution.polyline
    np.testing.assert_array_equal(a, b)


def test_som_wrp_stopped_early_is_patched_and_verifies(small):
    r = small[4.0].solve("som-wrp", seed=2, max_epochs=1)
    assert r.verdict.feasible
    assert "patched" in r.message or "all triangles covered" in r.message
    assert "phase" in r.message


def test_som_wrp_visibility_coverage_model(small):
    r = small[4.0].solve("som-wrp", seed=1, coverage="visibility")
    assert r.verdict.feasible and r.raw["ring_length"] > 0 and "coverage 'visibility'" in r.message
    with pytest.raises(ValueError, match="coverage"):
        small[4.0].solve("som-wrp", coverage="nope")


@pytest.mark.parametrize("d", [math.inf, 4.0])
@pytest.mark.parametrize("coverage", ["reach", "cover-set"])
def test_som_wrp_ring_called_covering_verifies_unpatched(small, d, coverage):
    """Soundness of the SOM's coverage rules: a ring the rule calls covering verifies as it is
    (no patch), with and without the clean-up that deletes nodes while the rule still holds."""
    p = small[d]
    for simplify in (True, False):
        r = p.solve("som-wrp", seed=4, coverage=coverage, patch=False, simplify=simplify)
        assert "all triangles covered" in r.message and " 0 triangle(s) uncovered" in r.message
        assert f"coverage {coverage!r}" in r.message
        assert r.verdict.feasible, (d, coverage, simplify, r.verdict.violations)


def test_reach_pairs_every_point_of_the_probe_triangle_sees_the_goal_triangle(small):
    """The relation of coverage="reach": for sampled pairs (goal t, probe u) random points of u
    d-see the whole of t (t inside the d-visibility polygon of the point), and u = t's own probe
    triangles are among t's coverers."""
    from formulations.geometry.mesh import visibility_polygon
    from formulations.som.wrp_coverage import reach_pairs

    p = small[4.0]
    mesh = p.mesh()
    probe, rel, inside = reach_pairs(p, mesh, 1.0)
    assert probe.longest_edges.max() <= 1.0 + 1e-12
    assert (rel.getnnz(axis=1) > 0).all()                          # every goal triangle coverable
    assert ((rel.multiply(inside)).getnnz(axis=1) > 0).all()       # from inside itself
    rng = np.random.default_rng(0)
    t, u = rel.nonzero()
    for k in rng.choice(t.size, size=12 if QUICK else 40, replace=False):
        w = rng.dirichlet(np.ones(3), size=3)
        for x in w @ probe.triangles[u[k]]:
            vis = visibility_polygon(p.map, x, p.visibility_range)
            goal = shapely.Polygon(mesh.triangles[t[k]])
            assert shapely.difference(goal, vis).area <= 1e-9 * goal.area + 1e-12
    # and it reaches farther than A2's rule: the area a ring segment may pass through to cover a
    # goal triangle (its coverers' union) is larger on average than the cover polygons holding it
    cover = p.cover_set()
    a2 = np.mean([shapely.union_all([cover.polygons[j] for j in cover.covering[i]]).area
                  for i in range(mesh.n_triangles)])
    assert np.asarray(rel @ probe.areas).mean() > 1.5 * a2


def test_som_wrp_beats_the_reference_on_potholes(shared_instances):
    """On potholes at d = 3 m the SOM with the sound probe-mesh rule (the default) gives a route
    > 10 % shorter than the decoupled reference (A2 Table 4: negative PDM at d = 3; with A2's
    cover-set rule it was 3 % longer, see the benchmark); it verifies and is never below the
    proven witness lower bound."""
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    p = WatchmanRoute(m, 3.0)
    reach = p.solve("som-wrp", seed=1, time_limit=60)
    ref = p.solve("decoupled", time_limit=60)
    assert reach.verdict.feasible and ref.verdict.feasible
    assert reach.objective < 0.9 * ref.objective
    lb = p.lower_bound(6, time_limit=20)
    assert lb.value <= reach.objective


def test_som_wrp_bad_probe_edge(small):
    for bad in (0.0, -1.0, math.inf, "1"):
        with pytest.raises(ValueError, match="probe_edge"):
            small[4.0].solve("som-wrp", probe_edge=bad)


def test_json_round_trip(small):
    for p in (small[math.inf], WatchmanRoute(two_holes(), 2.5, start=(1, 1), coverage_tolerance=2e-3)):
        q = model_from_json(model_to_json(p))
        assert isinstance(q, WatchmanRoute)
        assert q.visibility_range == p.visibility_range and q.start == p.start
        assert q.coverage_tolerance == p.coverage_tolerance
        np.testing.assert_array_equal(q.map.border, p.map.border)
        assert WatchmanRoute.from_dict(p.to_dict()).to_dict() == p.to_dict()
    assert F.WatchmanRoute is WatchmanRoute


@pytest.mark.parametrize("d", [0, -1.0, float("nan"), -math.inf])
def test_bad_range(d):
    with pytest.raises(ValueError, match="visibility_range"):
        WatchmanRoute(two_holes(), d)


def test_bad_inputs():
    m = two_holes()
    with pytest.raises(TypeError, match="visibility_range"):
        WatchmanRoute(m, "3")
    with pytest.raises(TypeError, match="map must be a PolygonMap"):
        WatchmanRoute([(0, 0), (1, 0), (1, 1)], 2.0)
    with pytest.raises(ValueError, match="start"):
        WatchmanRoute(m, 2.0, start=(3.5, 3.0))      # inside an obstacle
    with pytest.raises(ValueError, match="start"):
        WatchmanRoute(m, 2.0, start=(20.0, 3.0))     # outside the map
    with pytest.raises(ValueError, match="start"):
        WatchmanRoute(m, 2.0, start=(1.0, float("inf")))
    with pytest.raises(ValueError, match="coverage_tolerance"):
        WatchmanRoute(m, 2.0, coverage_tolerance=1.5)
    with pytest.raises(ValueError, match="coverage_spacing"):
        WatchmanRoute(m, 2.0, coverage_spacing=0.0)
    split = PolygonMap.rectangle(4, 2, holes=[[(1.5, -1), (2.5, -1), (2.5, 3), (1.5, 3)]])
    with pytest.raises(ValueError, match="components"):
        WatchmanRoute(split, 2.0)
    with pytest.raises(TypeError, match="unknown option"):
        WatchmanRoute(m, 2.0).solve("som-wrp", bogus=1)


def test_plot_draws_route_and_coverage(small):
    import matplotlib

    matplotlib.use("Agg")
    r = small[4.0].solve("decoupled")
    ax = r.solution.plot()
    assert ax.get_title().startswith("watchman route, d = 4")
    assert len(ax.lines) >= 1 and len(ax.patches) > 0
    import matplotlib.pyplot as plt

    plt.close("all")


@pytest.mark.parametrize("method", METHODS)
def test_potholes_routes_cover_the_map(shared_instances, method):
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    d = math.inf if QUICK else 5.0
    p = WatchmanRoute(m, d)
    r = p.solve(method, seed=1, time_limit=60)
    assert r.status is Status.FEASIBLE and r.verdict.feasible
    assert m.polyline_free(r.solution.polyline)
    assert r.objective > 0


# --- the witness lower bound ----------------------------------------------------------------------

@pytest.mark.parametrize("d", [math.inf, 4.0])
def test_lower_bound_never_exceeds_any_route(small, d):
    p = small[d]
    lb = p.lower_bound(8, seed=2)
    assert lb.status == "OPTIMAL" and len(lb.regions) == len(lb.witnesses) >= 1
    for method in METHODS:
        r = p.solve(method, seed=1)
        assert r.verdict.feasible
        assert lb.value <= r.objective + 1e-9, (method, lb.value, r.objective)
    # every witness region is convex and contains its witness's d-visible points
    from formulations.geometry.mesh import visibility_polygon
    for q, h in zip(lb.witnesses, lb.regions):
        assert abs(h.convex_hull.area - h.area) < 1e-9
        assert h.covers(visibility_polygon(p.map, q, d))


def test_lower_bound_of_a_corridor_is_positive_and_tight():
    """In a 20 x 1 corridor with d = 2 the route must reach within ~2 m of both ends and come back:
    at least 2 (20 - 2 - 2) minus the witnesses' slack; the decoupled route is near it."""
    p = WatchmanRoute(PolygonMap.rectangle(20, 1), 2.0)
    lb = p.lower_bound(6)
    r = p.solve("decoupled")
    assert 0.8 * 2 * (20 - 2 * 2) < lb.value <= r.objective + 1e-9
    assert lb.value > 0.75 * r.objective


def test_lower_bound_trivial_cases_and_errors():
    convex = WatchmanRoute(PolygonMap.rectangle(4, 3), math.inf)
    assert convex.lower_bound().value == 0.0        # one point sees the room
    with pytest.raises(ValueError, match="n_witnesses"):
        convex.lower_bound(0)
    with pytest.raises(ValueError, match="candidates"):
        convex.lower_bound(candidates=[(9.0, 9.0)])


def test_decoupled_placements(small):
    ka = small[4.0].solve("decoupled")
    sc = small[4.0].solve("decoupled", placement="set-cover")
    assert ka.verdict.feasible and sc.verdict.feasible
    with pytest.raises(ValueError, match="placement"):
        small[4.0].solve("decoupled", placement="grid")


def test_the_patch_covers_potholes_from_a_single_point(shared_instances):
    """The coverage patch turns a one-point route on potholes at d = 2 m into a route that verifies
    (it stopped after 4 rounds with 5 detours before, and som-wrp's 3-epoch ring there failed
    verify() with 0.479 m² uncovered: after 4 rounds every uncovered piece gets the cover polygons
    of all the triangles it overlaps)."""
    from formulations.watchman.routes import patch

    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    p = WatchmanRoute(m, 2.0)
    start = np.asarray(p.cover_set().polygons[0].centroid.coords[0])
    tour, note, complete = patch(p, WatchmanTour(start[None]))
    assert complete and "detour" in note
    v = p.verify(tour)
    assert v.feasible, v.violations
