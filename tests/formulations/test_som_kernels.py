"""The compiled SOM kernels (formulations.som.kernels) against the numpy/Python path they replace:
the same tours bit for bit, the same path lengths and moves per node, and certified visibility
verdicts that never contradict the exact (shapely) segment test."""

from __future__ import annotations

import numpy as np
import pytest

import formulations as F
from formulations.geometry.polygon_map import PolygonMap
from formulations.som import jit
from formulations.som.kernels import FAIL, move_nodes, node_hop, segment_verdict
from formulations.som.ring import oracle_for
from instances import shared_instances_dir

needs_numba = pytest.mark.skipif(not jit.ENABLED, reason="numba not installed (or NAVOPT_NO_JIT set): "
                                 "the SOMs run on the numpy/Python path only")


def maze() -> PolygonMap:
    return PolygonMap([(0, 0), (12, 0), (12, 8), (6, 8), (6, 6), (0, 6)],
                      holes=[[(2, 1), (3, 1), (3, 5), (2, 5)], [(7, 2), (9, 2), (9, 3), (7, 3)],
                             [(4, 3), (5, 2.5), (5.5, 4)]])


def maps():
    out = [("maze", maze())]
    base = shared_instances_dir()
    if base is not None:
        out.append(("potholes", PolygonMap.read(base / "polygon_maps" / "potholes.txt")))
    return out


def problem(m, n=15, seed=5):
    jit.allow_compile(None)  # the kernels are used directly here, outside a SOM call
    return F.MultiGoalTour(m, m.random_free_points(n, seed=seed))


CASES = [("som", {}), ("som-modified", {}), ("coadaptive-modified", {}), ("som-inspection", {}),
         ("som", {"winner": "geodesic"}), ("som-modified", {"candidates": 8}), ("som-modified", {"msnf": True})]


@needs_numba
@pytest.mark.parametrize("name,m", maps(), ids=[n for n, _ in maps()])
@pytest.mark.parametrize("method,opts", CASES, ids=[f"{m}{o or ''}" for m, o in CASES])
def test_compiled_and_python_paths_give_the_same_tour(name, m, method, opts):
    goals = m.random_free_points(17, seed=3)
    a = F.MultiGoalTour(m, goals)
    b = F.MultiGoalTour(m, goals)
    jit.allow_compile(None)  # what a SOM call without a time limit does first
    assert oracle_for(a).kernels is not None
    oracle_for(b).kernels = None  # the numpy/Python path of formulations.som.paths
    for seed in (0, 1):
        ra, rb = a.solve(method, seed=seed, **opts), b.solve(method, seed=seed, **opts)
        assert ra.solution.order == rb.solution.order
        assert ra.objective == rb.objective  # bit for bit


def random_states(fast, m, k, seed):
    """Nodes in W: random points, points on boundary edges and near vertices."""
    rng = np.random.default_rng(seed)
    pts = [m.random_free_points(k, seed=seed)]
    E = np.asarray(m.edges)
    t = rng.uniform(0, 1, (k, 1))
    e = E[rng.integers(0, len(E), k)]
    pts.append(e[:, 0] + t * (e[:, 1] - e[:, 0]))  # on the boundary (or a rounding error off it)
    V = np.asarray(m.vertices)
    pts.append(V[rng.integers(0, len(V), k)] + rng.normal(0, 1e-3, (k, 2)))
    P = np.vstack(pts)
    P = P[m.contains(P)]
    cells, tris, ins = fast.locate_state(P)
    return P, cells, tris, ins


def kernel_case(m, k, seed):
    """A problem on ``m``, its compiled oracle and ``k`` random node states of each kind."""
    p = problem(m)
    fast = oracle_for(p)
    return (p, fast, *random_states(fast, m, k, seed=seed))


@needs_numba
@pytest.mark.parametrize("name,m", maps(), ids=[n for n, _ in maps()])
def test_node_hop_equals_the_python_hop_and_mostly_decides(name, m):
    p, fast, P, cells, tris, ins = kernel_case(m, 150, seed=1)
    decided = 0
    for g in range(0, p.n, 3):
        for i in range(len(P)):
            x, y = float(P[i, 0]), float(P[i, 1])
            hop, length, ok = node_hop(fast.kernels.G, x, y, int(cells[i]), int(tris[i]), bool(ins[i]), g)
            if ok:
                decided += 1
                want = fast.scalar.hop(x, y, int(cells[i]), int(tris[i]), bool(ins[i]), g)
                assert (hop, length) == want, (i, g)
    assert decided > 0.7 * len(P) * len(range(0, p.n, 3))


@needs_numba
@pytest.mark.parametrize("name,m", maps(), ids=[n for n, _ in maps()])
def test_move_nodes_equals_move_towards(name, m):
    p, fast, P, cells, tris, ins = kernel_case(m, 100, seed=2)
    rng = np.random.default_rng(0)
    for g in range(0, p.n, 4):
        frac = rng.uniform(0.01, 1.0, len(P))
        frac[::7] = 1.0
        want = fast.move_towards(P, cells, g, frac, tris=tris, inside=ins, state=True)
        nodes, c, t, i = P.copy(), cells.copy(), tris.copy(), ins.copy()
        failed = np.empty(len(P), dtype=bool)
        move_nodes(fast.kernels.G, nodes, c, t, i, np.arange(len(P)), g, frac, failed)
        ok = ~failed
        assert ok.mean() > 0.7
        assert (nodes[ok] == want[0][ok]).all()
        assert (c[ok] == want[1][ok]).all()
        assert (i[ok] == want[3][ok]).all()
        assert (t[ok & i] == want[2][ok & i]).all()  # off the interior only the cell is read


@pytest.mark.parametrize("name,m", maps(), ids=[n for n, _ in maps()])
def test_segment_verdict_never_contradicts_the_exact_test(name, m):
    rng = np.random.default_rng(4)
    E = np.ascontiguousarray(m.edges, dtype=float).reshape(-1, 4)
    S = max(1.0, float(np.abs(m.vertices).max()))
    tol, eps = max(1e-9, 1e-13 * S * S), 1e-8 * S
    V = np.asarray(m.vertices)
    a = np.vstack([m.random_free_points(300, seed=7), V[rng.integers(0, len(V), 100)] + rng.normal(0, 1e-2, (100, 2))])
    b = np.vstack([V[rng.integers(0, len(V), 200)], m.random_free_points(200, seed=8)])
    a_in = m.contains(a)
    exact = m.segment_free(a, b)
    got = np.array([segment_verdict(a[k, 0], a[k, 1], b[k, 0], b[k, 1], bool(a_in[k]), k >= 200, E, tol, eps)
                    for k in range(len(a))])
    sure = got != FAIL
    assert sure.mean() > 0.9
    assert (got[sure] == exact[sure]).all()


@needs_numba
def test_a_short_time_limit_does_not_start_the_first_compilation():
    """A SOM call under a limit below jit.COMPILE_MIN_LIMIT, in a process where the kernels are not
    compiled, runs the plain path (same tour as without a limit); one without a limit allows them."""
    import subprocess
    import sys

    code = ("import formulations as F; from formulations.som import jit, kernels; from formulations.som.ring import "
            "oracle_for; p = F.MultiGoalTour(F.PolygonMap.rectangle(8, 6), [(7, 2), (1, 5), (6, 5)]); "
            "r = p.solve('som-modified', seed=0, time_limit=2); a = oracle_for(p).kernels is None; "
            "q = F.MultiGoalTour(F.PolygonMap.rectangle(8, 6), [(7, 2), (1, 5), (6, 5)]); s = q.solve('som-modified', seed=0); "
            "print(a, oracle_for(q).kernels is not None, r.solution.order == s.solution.order, r.objective == s.objective)")
    env = {**__import__("os").environ, "NAVOPT_WALL_CLOCK_GUARD": "0"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=300)
    assert out.stdout.split() == ["True", "True", "True", "True"], out.stderr[-2000:]
