"""TSPN: bad input, verify(), the exact branch-and-bound against enumeration, every heuristic
never better than the proven optimum, the touring SOCP on two solvers, seeds, serialisation."""

import itertools
import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Polygon, box

from solvers.forms.touring import Stop
from formulations.tspn.touring import touring_points
from formulations.tspn.model import TSPN
from formulations.common.regions import Disk, sample_region
from solvers import Status
from tests.conftest import QUICK, installed

HEURISTICS = ["touring", "som-interior", "som-attraction", "som-alternate", "som-polygonal", "gtsp"]
if installed("elkai"):
    HEURISTICS.append("gtsp-lkh")


def random_disks(seed, n, start=True):
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, 10, (n, 2))
    r = rng.uniform(0.3, 1.2, n)
    return TSPN(regions=tuple(Disk(tuple(x), float(y)) for x, y in zip(c, r)),
                start=(0.0, 0.0) if start else None)


def random_boxes(seed, n):
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, 10, (n, 2))
    w = rng.uniform(0.2, 1.0, (n, 2))
    return TSPN(regions=tuple(box(x - a, y - b, x + a, y + b) for (x, y), (a, b) in zip(c, w)))


def enumerate_optimum(p: TSPN) -> float:
    """Touring SOCP over every cyclic order (independent of the branch-and-bound)."""
    stops = p.stops()
    head = [Stop.point(p.start)] if p.start is not None else []
    rest = list(range(p.n)) if p.start is not None else list(range(1, p.n))
    first = [] if p.start is not None else [0]
    best = math.inf
    for perm in itertools.permutations(rest):
        seq = head + [stops[i] for i in first + list(perm)]
        best = min(best, touring_points(seq).length)
    return best


# --- bad input ------------------------------------------------------------------------------------
@pytest.mark.parametrize("kwargs, exc, match", [
    (dict(regions=()), ValueError, "at least one"),
    (dict(regions=(Disk((0, 0), 0.0),)), ValueError, "radius"),
    (dict(regions=(Disk((0, float("nan")), 1.0),)), ValueError, "center"),
    (dict(regions=(Polygon([(0, 0), (1, 0), (2, 0)]),)), ValueError, "zero area|invalid"),
    (dict(regions=(Polygon([(0, 0), (1, 1), (1, 0), (0, 1)]),)), ValueError, "invalid"),
    (dict(regions=((0, 0),)), TypeError, "Polygon or a Disk"),
    (dict(regions=(Disk((0, 0), 1),), start=(0, float("inf"))), ValueError, "start"),
    (dict(map="potholes", regions=(Disk((0, 0), 1),)), ValueError, "map"),
])
def test_bad_input_is_rejected_with_a_clear_message(kwargs, exc, match):
    with pytest.raises(exc, match=match):
        TSPN(**kwargs)


def test_bad_sampling_resolution():
    p = random_disks(0, 3)
    with pytest.raises(ValueError, match="resolution"):
        p.solve("gtsp", resolution=0.0)
    with pytest.raises(ValueError, match="resolution"):
        sample_region(Disk((0, 0), 1), -1)


# --- verify ---------------------------------------------------------------------------------------
def test_verify_measures_touching_against_the_true_geometry():
    p = TSPN(regions=(Disk((4, 0), 1), box(3, 2, 5, 4)), start=(0, 0))
    r = p.solve("bnb")
    assert r.verdict.feasible
    q = TSPN(regions=(Disk((4, 0), 1), Disk((0, 4), 1)), start=(0, 0))
    good = q.tour_of((0, 1), np.array([[3.0, 0.0], [0.0, 3.0]]))
    assert q.verify(good).feasible and q.verify(good).objective == pytest.approx(3 + 3 + 18 ** 0.5)
    bad = q.tour_of((0, 1), np.array([[3.0, -0.5], [0.0, 3.0]]))  # 0.118 away from disk 0
    v = q.verify(bad)
    assert not v.feasible and any("region 0" in s for s in v.violations)
    wrong = p.tour_of((0, 0), r.solution.points)
    assert not p.verify(wrong).feasible
    # a region touched in passing (not a visiting point) counts as visited
    q = TSPN(regions=(Disk((2, 0), 0.5), Disk((4, 0), 0.5)), start=(0, 0))
    assert q.verify(q.tour_of((0, 1), np.array([[2, 0], [3.5, 0]]))).feasible


# --- exactness --------------------------------------------------------------------------------------
@settings(max_examples=6 if QUICK else 20, deadline=None)
@given(seed=st.integers(0, 10_000), n=st.integers(3, 5), start=st.booleans())
def test_branch_and_bound_matches_enumeration(seed, n, start):
    p = random_disks(seed, n, start)
    r = p.solve("bnb")
    assert r.status is Status.OPTIMAL and r.gap == 0
    assert r.objective == pytest.approx(enumerate_optimum(p), rel=1e-6)


def test_branch_and_bound_on_boxes_and_its_time_limit():
    p = random_boxes(4, 5)
    r = p.solve("bnb")
    assert r.objective == pytest.approx(enumerate_optimum(p), rel=1e-6)
    big = random_disks(9, 14)
    limited = big.solve("bnb", time_limit=0.3)
    assert limited.status in (Status.FEASIBLE, Status.OPTIMAL)
    assert limited.bound <= limited.objective + 1e-9


@pytest.mark.parametrize("seed", [1, 2] if QUICK else [1, 2, 3, 4])
def test_every_heuristic_verifies_and_is_never_better_than_the_optimum(seed):
    for p in (random_disks(seed, 6), random_boxes(seed, 6)):
        opt = p.solve("bnb")
        assert opt.status is Status.OPTIMAL
        for m in HEURISTICS:
            opts = {"resolution": 1.5, "time_limit": 10} if m.startswith("gtsp") else {}
            r = p.solve(m, seed=seed, **opts)
            assert r.status is Status.FEASIBLE and r.verdict.feasible, m
            assert r.objective >= opt.objective * (1 - 1e-7), m


def test_gtsp_polish_and_touring_with_a_given_order():
    p = random_disks(5, 5)
    raw = p.solve("gtsp", resolution=1.5, time_limit=10)
    polished = p.solve("gtsp", polish=True, resolution=1.5, time_limit=10)
    assert polished.objective <= raw.objective + 1e-9
    again = p.solve("touring", order=list(raw.solution.order))
    assert again.objective <= raw.objective + 1e-9


def test_non_convex_regions_use_the_general_methods():
    ell = Polygon([(0, 0), (3, 0), (3, 1), (1, 1), (1, 3), (0, 3)])
    p = TSPN(regions=(ell, box(5, 5, 6, 6), Disk((6, 0), 0.5)), start=(8, 8))
    assert not p.all_convex and "bnb" not in p.methods()
    for m in ("som-alternate", "som-polygonal"):
        assert p.solve(m, seed=0).verdict.feasible
    assert p.solve("gtsp", resolution=1.0, time_limit=10).verdict.feasible


def test_soms_are_deterministic_by_seed():
    p = random_disks(7, 7)
    for m in ("som-interior", "som-attraction", "som-alternate", "som-polygonal"):
        a, b = p.solve(m, seed=3), p.solve(m, seed=3)
        assert a.objective == b.objective and a.solution.order == b.solution.order


@pytest.mark.skipif(not installed("cvxpy"), reason="cvxpy is not installed")
def test_touring_socp_agrees_on_clarabel_and_cvxpy():
    stops = [Stop.point((0, 0)), Stop.disk((4, 0), 1), Stop.polygon([(3, 3), (5, 3), (5, 5), (3, 5)]),
             Stop.disk((0, 4), 0.5)]
    a = touring_points(stops, method="clarabel")
    b = touring_points(stops, method="cvxpy")
    assert a.length == pytest.approx(b.length, rel=1e-6)


def test_json_round_trip():
    from formulations.app.serialize import model_from_json, model_to_json

    p = TSPN(regions=(Disk((1, 2), 0.5), box(3, 3, 4, 5)), start=(0, 0))
    q = model_from_json(model_to_json(p))
    assert q.to_dict() == p.to_dict()
    assert q.solve("bnb").objective == pytest.approx(p.solve("bnb").objective)


def test_plot_returns_axes():
    import matplotlib

    matplotlib.use("Agg")
    p = random_disks(0, 4)
    ax = p.solve("touring").solution.plot()
    assert ax.lines


def test_cetsp_instance_bnb_on_a_small_file(shared_instances):
    from instances.cetsp import read_cetsp

    inst = read_cetsp(shared_instances / "cetsp" / "cetsp-2d-cities_radius" / "concentricCircles1.cetsp")
    p = TSPN.from_cetsp(inst)
    assert p.n == 16
    r = p.solve("bnb", time_limit=5 if QUICK else 60)
    heur = p.solve("som-alternate", seed=0)
    assert r.bound <= heur.objective + 1e-9 and r.bound <= r.objective + 1e-9


# --- in a polygon map --------------------------------------------------------------------------
def small_map():
    from formulations.geometry.polygon_map import PolygonMap

    return PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]])


def test_map_bad_input():
    from formulations.geometry.polygon_map import PolygonMap

    m = small_map()
    with pytest.raises(ValueError, match="free space"):
        TSPN(map=m, regions=(box(3.5, 4, 4.5, 5),))
    with pytest.raises(ValueError, match="start"):
        TSPN(map=m, regions=(box(1, 1, 2, 2),), start=(5, 5))
    split = PolygonMap.rectangle(10, 10, holes=[[(4, -1), (6, -1), (6, 11), (4, 11)]])
    with pytest.raises(ValueError, match="cannot be reached"):
        TSPN(map=split, regions=(box(1, 1, 2, 2), box(8, 8, 9, 9)), start=(0.5, 0.5))
    with pytest.raises(ValueError, match="PolygonMap"):
        TSPN(map="potholes", regions=(box(1, 1, 2, 2),))
    p = TSPN(map=m, regions=(box(1, 4, 2, 5), Disk((5, 9), 0.5)), start=(0.5, 0.5))
    assert set(p.methods()) == {"gtsp", "gtsp-lkh", "reference", "som-interior", "som-attraction", "som-alternate",
                                "som-polygonal"}


def test_map_gtsp_paths_avoid_obstacles_and_the_euclidean_optimum_bounds_them():
    m = small_map()
    regs = (box(1, 4, 2, 5), box(8, 4, 9, 5), Disk((5, 9), 0.5))
    p = TSPN(map=m, regions=regs, start=(0.5, 0.5))
    r = p.solve("gtsp", resolution=0.3)
    assert r.verdict.feasible and m.polyline_free(r.solution.path)
    lower = TSPN(regions=regs, start=(0.5, 0.5)).solve("bnb")   # obstacles only lengthen paths
    assert lower.objective <= r.objective + 1e-9
    # a straight-line tour through the obstacle fails verify()
    cut = p.tour_of(r.solution.order, r.solution.points,
                    polyline=np.array([[0.5, 0.5], [1.5, 4.5], [8.5, 4.5], [5, 9], [0.5, 0.5]]))
    assert not p.verify(cut).feasible
    with pytest.raises(ValueError, match="resolution"):
        p.solve("gtsp", resolution=0.0)


def test_potholes_map(shared_instances):
    from formulations.geometry.polygon_map import PolygonMap
    from formulations.tspn.examples import random_regions_in_map

    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    regs = random_regions_in_map(m, 5, size=1.0, seed=2)
    p = TSPN(map=m, regions=regs, start=tuple(m.random_free_points(1, seed=3)[0]))
    r = p.solve("gtsp-lkh" if installed("elkai") else "gtsp", resolution=0.5, seed=1)
    assert r.verdict.feasible
    assert TSPN(regions=regs, start=p.start).solve("bnb").objective <= r.objective + 1e-9


# --- A4 in a polygon map: the SOM rules, the reference, the goal generator ------------------------
MAP_SOMS = ["som-interior", "som-attraction", "som-alternate", "som-polygonal"]


def a4_small_problem(n=6, seed=0, start=None):
    from formulations.tspn.examples import a4_goals

    m = small_map()
    return TSPN(map=m, regions=a4_goals(m, n, diameter=2.0, seed=seed), start=start)


def test_a4_goals_are_convex_in_free_space_within_the_diameter():
    import shapely

    from formulations.tspn.examples import a4_goals

    m = small_map()
    goals = a4_goals(m, 8, diameter=2.0, seed=3)
    assert len(goals) == 8
    free = m.free_space.buffer(1e-9)
    for g in goals:
        v = np.asarray(g.exterior.coords)
        assert free.covers(g) and g.area > 0
        assert g.convex_hull.area - g.area <= 1e-9
        assert np.linalg.norm(v[:, None] - v[None], axis=2).max() <= 2.0 + 1e-9
    # some goals overlap (A4: goals may overlap); the same seed gives the same goals
    assert any(a.intersection(b).area > 1e-9 for a, b in itertools.combinations(goals, 2))
    assert all(a.equals(b) for a, b in zip(goals, a4_goals(m, 8, diameter=2.0, seed=3)))
    assert not all(a.equals(b) for a, b in zip(goals, a4_goals(m, 8, diameter=2.0, seed=4)))
    for bad, match in ((dict(n=0), "n must"), (dict(diameter=0.0), "diameter"), (dict(overlapping=1.0), "overlapping")):
        kw = dict(n=3, diameter=2.0) | bad
        with pytest.raises(ValueError, match=match):
            a4_goals(m, **kw)
    # the shapely convexity check used by the model agrees
    assert all(shapely.is_valid(g) for g in goals)


def test_border_samples_follow_a4():
    from formulations.geometry.structures import border_samples

    # 4 corners; the 2-long sides every 0.5 (3 inner points each), the 0.4-long sides a midpoint each
    s = border_samples(box(0, 0, 2, 0.4), 0.5)
    assert len(s) == 4 + 2 * 3 + 2
    assert {tuple(p) for p in np.round(s, 9)} >= {(0, 0), (2, 0), (2, 0.4), (0, 0.4), (0, 0.2), (1, 0)}
    # in a map, segments on an obstacle's boundary are left out
    m = small_map()
    touching = box(3, 4, 4, 5)   # its right side lies on the obstacle (x = 4)
    pts = border_samples(touching, 0.25, m)
    assert not np.any(np.isclose(pts[:, 0], 4.0) & (pts[:, 1] > 4 + 1e-9) & (pts[:, 1] < 5 - 1e-9))
    with pytest.raises(ValueError, match="spacing"):
        border_samples(touching, 0.0)


@pytest.mark.parametrize("seed", [0, 1] if QUICK else [0, 1, 2, 3])
def test_som_rules_in_a_map_verify_and_never_beat_the_obstacle_free_optimum(seed):
    p = a4_small_problem(6 if QUICK else 8, seed, start=(0.5, 0.5))
    assert set(MAP_SOMS + ["reference"]) <= set(p.methods()) and "bnb" not in p.methods()
    lower = TSPN(regions=p.regions, start=p.start).solve("bnb")   # geodesic >= Euclidean: a proven bound
    assert lower.status is Status.OPTIMAL
    for m in MAP_SOMS + ["reference"]:
        r = p.solve(m, seed=seed)
        assert r.status is Status.FEASIBLE and r.verdict.feasible, (m, r.verdict.violations)
        assert p.map.polyline_free(r.solution.path), m
        assert r.objective >= lower.objective * (1 - 1e-7), m


def test_som_rules_in_a_map_are_deterministic_by_seed_and_handle_non_convex_goals():
    p = a4_small_problem(5, 2)
    for m in MAP_SOMS:
        a, b = p.solve(m, seed=5), p.solve(m, seed=5)
        assert a.objective == b.objective and a.solution.order == b.solution.order, m
        # a time limit stops the adaptation after the epoch it expires in; the tour still verifies
        limited = p.solve(m, seed=5, time_limit=1e-6)
        assert "time limit after 1 epochs" in limited.message and limited.verdict.feasible, m
    ell = Polygon([(7, 1), (9.5, 1), (9.5, 2), (8, 2), (8, 4), (7, 4)])   # non-convex, centroid inside
    u = Polygon([(0.5, 6), (3, 6), (3, 9), (2.5, 9), (2.5, 6.5), (1, 6.5), (1, 9), (0.5, 9)])  # centroid outside
    q = TSPN(map=small_map(), regions=(ell, u, box(7, 7, 8, 8), Disk((5, 9), 0.5)), start=(5, 1))
    assert not q.all_convex
    for m in MAP_SOMS + ["reference"]:
        assert q.solve(m, seed=1).verdict.feasible, m


def test_reference_is_deterministic_and_never_beats_the_touring_socp_of_its_order():
    for p in (random_boxes(3, 6), random_disks(2, 5)):
        ref = p.solve("reference", spacing=0.2)
        again = p.solve("reference", spacing=0.2)
        assert ref.objective == again.objective and ref.solution.order == again.solution.order
        socp = p.solve("touring", order=list(ref.solution.order))
        assert ref.objective >= socp.objective - 1e-6
        assert ref.objective <= socp.objective * 1.05   # the sampled refinement is close to the optimum of the order
    with pytest.raises(ValueError, match="permutation"):
        random_boxes(3, 4).solve("reference", order=[0, 1, 1, 2])


def test_a4_on_potholes_2a(shared_instances):
    from formulations.geometry.polygon_map import PolygonMap
    from formulations.tspn.examples import a4_potholes_2a

    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    p = a4_potholes_2a(m)
    assert p.n == 13 and p.all_convex and p.start is None   # TSPN checked the goals lie in free space
    for g in p.regions:
        v = np.asarray(g.exterior.coords)
        assert np.linalg.norm(v[:, None] - v[None], axis=2).max() <= 2.0 + 1e-9   # map_2: diameter < d = 2 m
    lower = TSPN(regions=p.regions).solve("bnb", time_limit=20)
    ref = p.solve("reference")
    assert ref.verdict.feasible and ref.objective >= lower.bound - 1e-9
    for rule in MAP_SOMS:
        r = p.solve(rule, seed=0)
        assert r.verdict.feasible and r.objective >= lower.bound - 1e-9, rule
