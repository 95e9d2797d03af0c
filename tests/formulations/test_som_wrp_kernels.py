"""som-wrp on the compiled kernels (issue 19 item 6): the same routes as before the kernels (records of
commit 8ece21d, the numpy path), the compiled and Python paths give the same routes bit for bit, and
the coverage kernel's certain verdicts never contradict shapely's exact predicates."""

from __future__ import annotations

import hashlib
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely

from formulations.geometry.mesh import triangulate
from formulations.geometry.polygon_map import PolygonMap
from formulations.som import jit
from formulations.som.kernels import FAIL
from formulations.som.wrp import wrp_oracle, wrp_som
from formulations.som.wrp_kernels import CoverageKernel, segment_meets_triangle, segments_free
from formulations.som.wrp_coverage import WrpCoverage
from formulations.watchman import WatchmanRoute, random_hall
from instances import shared_instances_dir

GOLDEN = Path(__file__).parent / "golden" / "som_wrp_golden.json"
needs_numba = pytest.mark.skipif(not jit.ENABLED, reason="numba not installed (or NAVOPT_NO_JIT set): "
                                 "som-wrp runs on the Python path only")


def maps() -> dict:
    out = {"hall-0": random_hall(0), "hall-1": random_hall(1),
           "rect": PolygonMap.rectangle(8, 6, holes=[[(3, 1), (5, 1), (5, 4), (3, 4)]])}
    base = shared_instances_dir()
    if base is not None:
        out["potholes"] = PolygonMap.read(base / "polygon_maps" / "potholes.txt")
    return out


MAPS = maps()
RECORDS = json.loads(GOLDEN.read_text())


def run(p, rec):
    return wrp_som(p, seed=rec["seed"], coverage=rec["coverage"], max_epochs=rec["max_epochs"], patch=False)


def problem(rec):
    if rec["map"] not in MAPS:
        pytest.skip(f"map {rec['map']!r} needs ../shared/instances (absent)")
    return WatchmanRoute(MAPS[rec["map"]], math.inf if rec["d"] == "inf" else float(rec["d"]))


def fingerprint(r) -> dict:
    poly = np.ascontiguousarray(r.solution.polyline, dtype=float)
    return {"length": repr(float(r.solution.length)), "ring_length": repr(float(r.raw["ring_length"])),
            "epochs": r.raw["epochs"], "nodes": r.raw["nodes"], "route_points": len(poly),
            "route_sha256": hashlib.sha256(poly.tobytes()).hexdigest()}


@pytest.mark.parametrize("rec", RECORDS, ids=[f"{r['map']}-d{r['d']}-{r['coverage']}-s{r['seed']}" for r in RECORDS])
def test_same_route_as_recorded_before_the_kernels(rec):
    """Routes, ring lengths, epochs and node counts as recorded at commit 8ece21d (numpy path)."""
    jit.allow_compile(None)
    got = fingerprint(run(problem(rec), rec))
    assert got == {k: rec[k] for k in got}


@needs_numba
@pytest.mark.parametrize("rec", [r for r in RECORDS if r["map"] in ("hall-0", "rect")][:5],
                         ids=lambda r: f"{r['map']}-d{r['d']}-{r['coverage']}")
def test_compiled_and_python_paths_give_the_same_route(rec):
    jit.allow_compile(None)
    a, b = problem(rec), problem(rec)
    assert wrp_oracle(a, a.cover_set().mesh).kernels is not None
    wrp_oracle(b, b.cover_set().mesh).kernels = None  # and with it the coverage kernel
    for seed in (rec["seed"], rec["seed"] + 7):
        ra = wrp_som(a, seed=seed, coverage=rec["coverage"], patch=False)
        rb = wrp_som(b, seed=seed, coverage=rec["coverage"], patch=False)
        assert ra.solution.polyline.tobytes() == rb.solution.polyline.tobytes()
        assert ra.raw == rb.raw | {"t_init": ra.raw["t_init"]}


def random_segments(m, mesh, k, seed):
    """Segments in and around W: random, from mesh vertices, along boundary edges and mesh edges,
    ending on edges, and points."""
    rng = np.random.default_rng(seed)
    free = m.random_free_points(2 * k, seed=seed)
    V = mesh.triangles.reshape(-1, 2)
    E = np.asarray(m.edges)
    t = rng.uniform(0, 1, (k, 1))
    e = E[rng.integers(0, len(E), k)]
    on_edge = e[:, 0] + t * (e[:, 1] - e[:, 0])
    tri = mesh.triangles[rng.integers(0, mesh.n_triangles, k)]
    along = tri[:, 0] + rng.uniform(0, 1, (k, 1)) * (tri[:, 1] - tri[:, 0])
    A = np.vstack([free[:k], V[rng.integers(0, len(V), k)], on_edge, along, free[:k]])
    B = np.vstack([free[k:], free[k:], e[:, 1] + 0.3 * t * (e[:, 0] - e[:, 1]), tri[:, 1], free[:k]])
    return A, B


@pytest.mark.parametrize("name", ["hall-0", "rect", "potholes"])
def test_segment_meets_triangle_never_contradicts_shapely(name):
    if name not in MAPS:
        pytest.skip("potholes needs ../shared/instances (absent)")
    m = MAPS[name]
    mesh = triangulate(m, 1.0)
    A, B = random_segments(m, mesh, 60, seed=2)
    S = max(1.0, float(np.abs(m.vertices).max()))
    tol = max(1e-9, 1e-13 * S * S)
    geoms = np.array([shapely.Point(a) if (a == b).all() else shapely.LineString([a, b]) for a, b in zip(A, B)])
    tris = shapely.polygons(mesh.triangles)
    exact = shapely.intersects(geoms[:, None], tris[None, :])
    got = np.array([[segment_meets_triangle(a[0], a[1], b[0], b[1], mesh.triangles, t, tol)
                     for t in range(mesh.n_triangles)] for a, b in zip(A, B)])
    sure = got != FAIL
    assert sure.mean() > 0.95  # the degenerate families above (along edges, from vertices) are a third
    assert ((got == 1) == exact)[sure].all()
    assert (got == 1).any() and (got == 0).any()


@pytest.mark.parametrize("coverage", ["cover-set", "reach"])
@pytest.mark.parametrize("name", ["hall-0", "potholes"])
def test_coverage_kernel_cells_equal_the_python_path(name, coverage):
    """Status 1: the segment is free and its cells are polys_of's; status 0: it is blocked."""
    if name not in MAPS:
        pytest.skip("potholes needs ../shared/instances (absent)")
    m = MAPS[name]
    p = WatchmanRoute(m, 3.0)
    cover = p.cover_set()
    oracle = wrp_oracle(p, cover.mesh)
    reach = None
    if coverage == "reach":
        from formulations.som.wrp_coverage import probe_edge_length, reach_pairs

        reach = reach_pairs(p, cover.mesh, probe_edge_length(p, None))
    cov = WrpCoverage(cover, oracle, None, reach)
    mesh = cover.mesh if reach is None else reach[0]
    kernel = CoverageKernel(m, mesh.triangles, cov.contains)
    A, B = random_segments(m, mesh, 80, seed=5)
    status, cells = kernel.cells(A, B)
    free = m.segment_free(A, B)
    assert (free[status == 1]).all() and not (free[status == 0]).any()
    ok = np.flatnonzero(status == 1)
    # the free-to-free segments and the points are decided; most of the degenerate families are not
    assert (status != FAIL).mean() > 0.3 and ok.size > 50 and (status == 0).any()
    want = cov.polys_of([np.array([A[k], B[k]]) for k in ok])
    for k, w in zip(ok, want):
        assert sorted(cells[k].tolist()) == sorted(w.tolist())


@needs_numba
def test_a_short_time_limit_keeps_som_wrp_off_the_first_compilation():
    """In a fresh process a som-wrp call under a limit below jit.COMPILE_MIN_LIMIT runs the Python path
    (ring and coverage: nothing compiles inside its limit), with the same route as a call without one."""
    import os
    import subprocess
    import sys

    code = ("from formulations.geometry import PolygonMap; from formulations.watchman import WatchmanRoute; "
            "from formulations.som.wrp import wrp_oracle, wrp_som; from formulations.som.wrp_coverage import WrpCoverage; "
            "m = PolygonMap.rectangle(8, 6, holes=[[(3, 1), (5, 1), (5, 4), (3, 4)]]); p = WatchmanRoute(m, 2.0); "
            "r = wrp_som(p, seed=4, coverage='cover-set', time_limit=20, patch=False); c = p.cover_set(); "
            "o = wrp_oracle(p, c.mesh); a = o.kernels is None and WrpCoverage(c, o).kernel is None; "
            "q = WatchmanRoute(m, 2.0); s = wrp_som(q, seed=4, coverage='cover-set', patch=False); "
            "cq = q.cover_set(); oq = wrp_oracle(q, cq.mesh); "
            "print(a, oq.kernels is not None and WrpCoverage(cq, oq).kernel is not None, "
            "r.solution.polyline.tobytes() == s.solution.polyline.tobytes())")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300,
                         env={**os.environ, "NAVOPT_WALL_CLOCK_GUARD": "0"})
    assert out.stdout.split() == ["True", "True", "True"], out.stderr[-2000:]


@pytest.mark.parametrize("name", ["hall-0", "potholes"])
def test_centroid_pair_visibility_equals_the_exact_test(name):
    """reach_pairs' visibility filter: the compiled certain verdicts plus the exact test for the rest
    give segment_free's answer for every (goal triangle centroid, probe triangle centroid) pair."""
    if name not in MAPS:
        pytest.skip("potholes needs ../shared/instances (absent)")
    m = MAPS[name]
    mesh, probe = triangulate(m, 3.0), triangulate(m, 1.0)
    rng = np.random.default_rng(1)
    t = rng.integers(0, mesh.n_triangles, 4000)
    u = rng.integers(0, probe.n_triangles, 4000)
    A, B = mesh.centroids[t], probe.centroids[u]
    got = segments_free(m, A, B, mesh.triangles, t)
    assert got.dtype == bool and (got == m.segment_free(A, B)).all()
    assert got.any() and not got.all()
