"""The self-organising map for the watchman route problem with restricted visibility range d (A2 §3–§4,
Algorithm 1): visible-area initialisation, alternate goal, three-phase adaptation.

With numba the ring runs on the compiled kernels of :mod:`formulations.som.kernels` (through
:class:`~formulations.som.paths.FastPaths`) and the ring segments' coverage on those of
:mod:`formulations.som.wrp_kernels`; without it (or with ``NAVOPT_NO_JIT=1``) on the numpy/shapely
path.  Both give the same routes bit for bit (``tests/formulations/test_som_wrp_kernels.py``, which
also checks routes recorded before the kernels)."""

from __future__ import annotations

import time
from typing import Any

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import LineString

from solvers import Result

from ..common.polylines import polyline_length
from ..geometry.partition import ApproximatePaths, ConvexPartition
from .inspection import closest_on_polyline
from .jit import allow_compile
from .paths import FastPaths
from .ring import EpochClock, Ring, adaptation_gains
from .wrp_coverage import WrpCoverage, probe_edge_length, reach_pairs, seen_pairs

#: A2 §4.4 and §3 (digest §3): parameters of the d-WRP SOM
WRP_SOM_PARAMETERS = dict(
    sigma0=10.0,            # σ, the neighbourhood gain
    learning_rate=0.6,      # μ (fixed)
    neighbouring_factor=8.0,  # f: neighbourhood limit δ = m/f (A2 prints "δ = mf", digest §13 item 4)
    alpha=0.1,              # listed by A2 §4.4; the per-epoch rule it gives is σ ← σ(1 − 0.001k), so unused
    deletion_steps=8,       # s: nodes that did not win in the last s epochs are deleted (phase 1)
    max_epochs=180,         # termination: all triangles covered, or 180 steps
    initial_nodes=0.1,      # initial m = 0.1 × number of triangles
    phase_one=0.85,         # creation and deletion until 85 % of the triangles are covered
    phase_two=0.95,         # creation without deletion until 95 %
    beta_min=1e-5,          # β-condition: neighbours move only when β > 10⁻⁵
)


def wrp_ring_class():

    class _WrpRing(Ring):
        """The shared SOM ring, with nodes kept inside ``W``: a node that moved along an obstacle
        edge can land a rounding error inside the obstacle; it is nudged towards the centre of its
        convex cell (by 10⁻⁷ of the distance), so the ring's segments stay collision-free."""

        def _nudge(self, idx) -> None:
            idx = np.asarray(idx, dtype=np.int64)
            if not idx.size:
                return
            out = idx[~self.oracle.map.contains(self.nodes[idx])]
            if not out.size:
                return
            self.moved_by_hand(out)
            centres = self.oracle._wrp_cell_centres
            for _ in range(12):
                c = centres[np.maximum(self.cells[out], 0)]
                self.nodes[out] += 1e-7 * (c - self.nodes[out])
                out = out[~self.oracle.map.contains(self.nodes[out])]
                if not out.size:
                    break

        def adapt(self, winner, g, gains) -> None:
            super().adapt(winner, g, gains)
            self._nudge(np.flatnonzero(np.asarray(gains) > 0))

        def insert(self, position, point, cell=None) -> None:
            super().insert(position, point, cell)
            self._nudge([position])

    return _WrpRing


def wrp_oracle(problem, mesh) -> FastPaths:
    """The node–goal path oracle of the d-WRP SOM on ``mesh`` (its centroids are the goals), cached on
    the problem: ``pa``-refined approximate shortest paths (A2 §3.3) whose ``kernels`` (the compiled
    ring and, with them, the compiled coverage of :mod:`formulations.som.wrp_kernels`) are used
    when numba is there; setting ``kernels = None`` keeps a problem on the Python path (same routes).

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> from formulations.watchman import WatchmanRoute
    >>> p = WatchmanRoute(PolygonMap.rectangle(6, 4, holes=[[(2, 1), (4, 1), (4, 3), (2, 3)]]), 3.0)
    >>> mesh = p.cover_set().mesh
    >>> wrp_oracle(p, mesh) is wrp_oracle(p, mesh), len(wrp_oracle(p, mesh).goals) == mesh.n_triangles
    (True, True)
    """
    partition = problem._cached("partition", lambda: ConvexPartition(problem.map))
    return problem._cached(("wrp-oracle", id(mesh)), lambda: FastPaths(ApproximatePaths(
        problem.map, mesh.centroids, refinement="pa", partition=partition, graph=problem.visibility_graph)))


def closest_ring_point(oracle, ring, cov, cand: int, g: int, dist: float):
    """A2 Algorithm 1 steps 2–4: on the ring segments from ``cand`` to its two neighbours, the
    point closest (Euclidean) to goal ``g``; returns ``(point, path length, insert position)`` when
    its path to the goal is shorter than ``dist`` (a new node goes there), else ``(None, dist, None)``."""
    m = ring.m
    found = (None, dist, None)
    segs, positions = (cand, (cand - 1) % m), (cand + 1, cand)  # the segments to the next and previous node
    qs = np.array([closest_on_polyline(cov.seg_paths[seg], oracle.goals[g]) for seg in segs])
    cells, tris, inside = oracle.locate_state(qs)
    for k, pos in enumerate(positions):
        if cells[k] >= 0:
            length = oracle.point_hop(qs[k], cells[k], tris[k], inside[k], g)[1]
            if length < found[1] - 1e-12:
                found = (qs[k], length, pos)
    return found


def alternate_fraction(path: np.ndarray, region) -> float:
    """Fraction of the path's length at which it first enters ``region`` (A2's alternate goal: the
    intersection of the node→centroid path with the polygons holding the goal triangle), moved a
    quarter of the remaining way towards the centroid."""
    total = polyline_length(path)
    if total <= 0:
        return 1.0
    line = LineString(path)
    inter = line.intersection(region)
    if inter.is_empty:
        return 1.0
    coords = shapely.get_coordinates(inter)
    s = float(shapely.line_locate_point(line, shapely.points(coords)).min())
    # a quarter of the way on from the entry point towards the centroid: a target strictly inside,
    # so the winner (moving a fraction mu of the way at each step) does enter the polygon
    s += 0.25 * (total - s)
    return min(1.0, max(0.0, s / total))


def hull_closed_path(problem, points: np.ndarray) -> np.ndarray:
    """The convex hull of ``points`` (ignoring obstacles), its vertices joined by shortest paths."""
    from scipy.spatial import ConvexHull, QhullError

    pts = np.unique(points, axis=0)
    if len(pts) >= 3:
        try:
            hull = pts[ConvexHull(pts).vertices]
        except QhullError:
            o = np.lexsort((pts[:, 1], pts[:, 0]))
            hull = pts[[o[0], o[-1]]]
    elif len(pts) == 2:
        hull = pts
    else:
        return pts[:1]
    pp = problem._geodesics(hull)
    return pp.tour_polyline(list(range(len(hull))))


def place_on(poly: np.ndarray, m: int, rng) -> np.ndarray:
    """``m`` points equidistant along a closed polyline, starting at a random point."""
    seg = np.linalg.norm(np.diff(poly, axis=0), axis=1) if len(poly) > 1 else np.zeros(0)
    total = float(seg.sum())
    if total <= 0:
        return np.repeat(poly[:1], m, axis=0)
    cum = np.r_[0.0, np.cumsum(seg)]
    s = (rng.uniform(0, total) + np.arange(m) * total / m) % total
    k = np.clip(np.searchsorted(cum, s, side="right") - 1, 0, len(seg) - 1)
    t = np.where(seg[k] > 0, (s - cum[k]) / np.maximum(seg[k], 1e-300), 0.0)
    return poly[k] + t[:, None] * (poly[k + 1] - poly[k])


def wrp_som(problem, *, time_limit=None, seed=None, max_edge=None, max_epochs=None,
             patch: bool = True, simplify: bool = True, coverage: str = "reach",
             probe_edge: float | None = None) -> Result:
    r"""A2's SOM for the d-WRP (A2 §3.5 and Algorithm 1 with the d-WRP changes; digest §3).

    * **Supporting structures**: the triangular mesh (:meth:`WatchmanRoute.mesh`, longest edge
      ``≤ d``: our stand-in for *triangle*'s area limit of Table A1) and the convex cover set of
      diameter ``d``.  Goals are the triangle centroids; node→goal paths are the ``pa``-refined
      approximate shortest paths (digest §1.3), ring segments the point–point approximate paths.
    * **Coverage** of the ring: from the cells its segments pass through (:class:`WrpCoverage`;
      A2: the cover polygons; default: the probe triangles of ``coverage="reach"``, below),
      recomputed at the start of every epoch and updated after every adaptation (for the segments
      next to moved nodes).
    * **Initialisation**: visible area ``a_i`` of each triangle = total area of the triangles of
      the polygons holding it (each triangle counted once); the triangles with
      ``a_i ≥ a_max − median(a)``; the convex hull of their centroids joined by shortest paths;
      ``m = 0.1 × n_triangles`` nodes placed equidistantly from a random point (``seed``).
    * **Epoch**: the centroids of the triangles uncovered at its start, in random order; a goal
      covered meanwhile is skipped, and so is a goal whose triangle lies in a polygon holding an
      earlier goal of the epoch (A2 §3.5: "the coverage is updated by adding all triangles
      associated to the convex polygons that are incident with the presented triangle after the
      winner node adaptation").  Winner: A2 Algorithm 1 (regular candidate by node–goal
      distance, the closest points on the paths to its two ring neighbours may create a new node,
      an inhibited candidate is duplicated).  *Alternate goal*: the first point where the winner's
      path to the centroid enters a cover polygon holding the goal triangle; the winner moves
      ``β`` of the way to it along the path, ``β = μ f(σ, l)``; the neighbours move along their own
      paths to the centroid by ``β_l`` times the same fraction (the digest is silent on the
      neighbours' target: this choice needs no path per neighbour).  β-condition: neighbours move
      only when ``β > 10⁻⁵``.
    * **Three phases** by the share of covered triangles at the start of an epoch: (1) below
      85 %: creation and deletion (a node that has not *won* in the last ``s = 8`` epochs is
      deleted, as in :mod:`formulations.som.inspection`), ``δ = 0.99^k m/f``; (2) below 95 %:
      creation without deletion, ``δ = 0.99^k m_l/f`` with ``m_l`` the node count after the last
      deletion; (3) the winner only adapts, no node creation (the winner is the nearest node not
      yet a winner in the epoch).  Phases never go back.
    * ``σ ← σ(1 − 0.001k)`` after epoch ``k`` (A2 §4.4; the ``α = 0.1`` listed there is not used by
      this rule), ``μ = 0.6``, ``f = 8``.
    * ``coverage="visibility"`` (not in A2): a cover polygon also covers every triangle it fully
      d-sees (:func:`seen_pairs`), a sound and larger coverage relation.
    * ``coverage="reach"`` (not in A2; the default): the ring's segments are located in a finer
      *probe* mesh (longest edge ``probe_edge``, default ``min(d, √A/4)/3``) and a probe triangle
      covers every goal triangle all of whose points each of its points d-sees
      (:func:`reach_pairs`): sound, and close to the sensor's real reach.  Why: A2's rule only
      credits a segment with the cover polygons it passes through, of diameter ``≤ d``; on
      potholes at d = 3 m they hold 2.9 triangles (1.9 m²) on average, so a goal triangle counts
      as covered only from a few m² around it while the sensor sees a disk of 28 m²; the ring
      must then wind through nearly every polygon, and the SOM's routes came out 2.7 % (d = 3)
      and 13.7 % (d = 2; 20 runs each, as A2) *longer* than the proven decoupled reference, where
      A2 Table 4 reports its SOM 4.8–17.8 % and up to 7.5 % shorter: not reproduced
      (``benchmarks/results/watchman.md``).  ``"reach"`` is this project's rule, not A2's; with it
      the routes are 28.0 % and 16.9 % shorter.  The visible-area
      initialisation, the goals, the phases and the alternate goal (the entry of the winner's path
      into the union of the cells covering the goal) are A2's in every mode; the cells "incident
      with the presented triangle" of the epoch bookkeeping are the probe triangles inside it.
    * ``simplify=True`` (not in A2): after full coverage, ring nodes whose removal keeps every
      triangle covered and shortens the ring are deleted (the raw ring's length is in the message
      and in ``Result.raw["ring_length"]``).
    * **Termination**: every triangle covered, 180 epochs, or ``time_limit`` (checked per goal).
      A ring that still leaves triangles uncovered is patched with detours to their cover polygons
      (said in the message), so the route always verifies.

    References
    ----------
    Faigl & Přeučil 2011 (A2) §3.5, §4.4, Table 4; Faigl 2010 (IEEE TNN 21(10)); digest_003.md §3,
    §13 item 4 (``δ = m/f``).
    """

    P = WRP_SOM_PARAMETERS
    rng = np.random.default_rng(seed)
    clock = EpochClock(time_limit)
    t0 = time.perf_counter()
    cover = problem.cover_set(max_edge)
    mesh = cover.mesh
    T = mesh.n_triangles
    centroids = mesh.centroids
    partition = problem._cached("partition", lambda: ConvexPartition(problem.map))
    allow_compile(time_limit)  # numba's first compilation only where the limit leaves time for it
    oracle = wrp_oracle(problem, mesh)
    seen = reach_rel = None
    if coverage == "visibility":
        seen = problem._cached(("wrp-seen", id(mesh)), lambda: seen_pairs(problem, cover))
    elif coverage == "reach":
        h = probe_edge_length(problem, probe_edge)
        reach_rel = problem._cached(("wrp-reach", id(mesh), h), lambda: reach_pairs(problem, mesh, h))
    elif coverage != "cover-set":
        raise ValueError(f"coverage must be 'cover-set', 'visibility' or 'reach', got {coverage!r}")
    t_init = time.perf_counter() - t0
    cov = WrpCoverage(cover, oracle, seen, reach_rel)
    # visible area a_i: the triangles of the polygons holding triangle i (each counted once); A2's
    # cover-set relation in every coverage mode
    reach = (cov.in_poly @ (cov.tri_poly if reach_rel is None else cov.in_poly).T).tocsr()
    reach.data[:] = 1
    a = np.asarray(reach @ mesh.areas).ravel()
    chosen = np.flatnonzero(a >= a.max() - np.median(a) - 1e-12 * a.max())
    init_path = hull_closed_path(problem, centroids[chosen])
    m0 = max(3, int(round(P["initial_nodes"] * T)))
    if not hasattr(oracle, "_wrp_cell_centres"):
        oracle._wrp_cell_centres = np.array([c.centroid.coords[0] for c in partition.cell_polygons()])
    ring = wrp_ring_class()(place_on(init_path, m0, rng), oracle)
    ring._nudge(np.arange(ring.m))
    cov.rebuild(ring)
    f, mu, sigma = P["neighbouring_factor"], P["learning_rate"], P["sigma0"]
    last_won = np.zeros(ring.m, dtype=np.int64)
    m_last_deletion = ring.m
    phase = 1
    k = 0
    stop = "epoch limit"
    # the union of the cells covering each goal (the alternate goal's region), shared by the runs on
    # this problem's mesh and coverage relation
    union_cache: dict[int, Any] = problem._cached(
        ("wrp-unions", id(mesh), coverage, None if reach_rel is None else id(reach_rel[0])), dict)

    def seers_of(t):
        return cov.tri_poly.indices[cov.tri_poly.indptr[t]:cov.tri_poly.indptr[t + 1]]

    def cells_in(t):
        return cov.goal_cells.indices[cov.goal_cells.indptr[t]:cov.goal_cells.indptr[t + 1]]

    epochs = max_epochs if max_epochs is not None else P["max_epochs"]
    covered = cov.covered()
    expired = False
    for k in range(1, epochs + 1):
        cov.rebuild(ring)
        covered = cov.covered()
        share = covered.mean()
        if covered.all():
            stop = "all triangles covered"
            break
        phase = max(phase, 1 if share < P["phase_one"] else 2 if share < P["phase_two"] else 3)
        m_ref = ring.m if phase == 1 else m_last_deletion
        limit = 0.99 ** k * m_ref / f
        inhibited = np.zeros(ring.m, dtype=bool)
        assumed = np.zeros(cov.n_cells, dtype=bool)  # cells reached by a winner in this epoch
        for g in rng.permutation(np.flatnonzero(~covered)):
            if clock.expired:
                expired = True
                break
            if cov.is_covered(g):
                continue
            if assumed[seers_of(g)].any():
                continue
            excluded = inhibited if phase == 3 and not inhibited.all() else None
            cand, dist = ring.select_winner(int(g), excluded=excluded)
            if cand < 0:
                continue
            w = cand
            if phase < 3:
                best_new, best_d, best_pos = closest_ring_point(oracle, ring, cov, cand, int(g), dist)
                if best_new is not None or inhibited[cand]:
                    point = best_new if best_new is not None else ring.nodes[cand].copy()
                    pos = best_pos if best_new is not None else cand + 1
                    ring.insert(pos, point)
                    cov.insert(pos)
                    inhibited = np.insert(inhibited, pos, False)
                    last_won = np.insert(last_won, pos, k)
                    w, dist = pos, best_d
                    cov.update(ring, [pos - 1, pos])
            # alternate goal: where the winner's path first enters a polygon holding triangle g
            if g not in union_cache:
                union_cache[g] = shapely.union_all([cov.cell_geoms[j] for j in seers_of(g)])
            path = oracle.node_goal_path(ring.nodes[w], ring.cells[w], int(g), ring.tris[w], ring.inside[w])
            frac = alternate_fraction(path, union_cache[g])
            if phase == 3:  # winner only
                gains = np.zeros(ring.m)
                gains[w] = mu
            else:
                gains = adaptation_gains(ring.m, w, mu, sigma, limit, P["beta_min"])
            ring.adapt(w, int(g), gains * frac)
            moved = np.flatnonzero(gains > 0)
            cov.update(ring, np.r_[moved - 1, moved])
            last_won[w] = k
            inhibited[w] = True
            assumed[cells_in(g)] = True
        if expired:
            stop = "time limit"
            break
        if phase == 1:
            stale = last_won <= k - P["deletion_steps"]
            if stale.any() and ring.m - stale.sum() >= 3:
                ring.delete(stale)
                last_won = last_won[~stale]
                m_last_deletion = ring.m
        sigma *= 1.0 - 0.001 * k
    else:
        cov.rebuild(ring)
        covered = cov.covered()
        if covered.all():
            stop = "all triangles covered"
    if expired or not covered.all():
        cov.rebuild(ring)
        covered = cov.covered()
    ring_length = polyline_length(cov.route())
    n_removed = cov.simplify(ring) if simplify and covered.all() else 0
    route = cov.route()
    n_unc = int((~covered).sum())
    msg = (f"som-wrp: {stop} after {k} epoch(s), phase {phase}, m = {ring.m} nodes, {T} triangles, "
           f"{len(cover.polygons)} cover polygons, coverage {coverage!r}"
           + (f" ({cov.n_cells} probe triangles)" if reach_rel is not None else "")
           + f", {n_unc} triangle(s) uncovered by the ring; "
           f"T_init {t_init:.2f} s; ring length {ring_length:.6g}"
           + (f", {n_removed} redundant node(s) removed -> {polyline_length(route):.6g}" if simplify else ""))
    if n_unc and patch:
        cent = np.array([cover.polygons[int(cover.covering[t][0])].centroid.coords[0]
                         for t in np.flatnonzero(~covered)])
        route = problem._with_detours(route, np.unique(cent, axis=0))
        msg += f"; patched with detours to the cover polygons of the {n_unc} uncovered triangle(s)"
    return problem._finish(route, ring.nodes.copy(), msg, patch=patch,
                           raw={"ring_length": ring_length, "epochs": k, "phase": phase, "nodes": ring.m,
                                "triangles": T, "cover_polygons": len(cover.polygons), "cells": cov.n_cells,
                                "t_init": t_init})
