"""The methods of :class:`WatchmanRoute`: A2's decoupled reference, A4's cover set as TSPN goals, A2's SOM."""

from __future__ import annotations

import numpy as np
import shapely
import shapely.affinity

from solvers import Result, Status, solve

from ..geometry.partition import sensing_locations
from ..multigoal import MultiGoalTour
from ..som.wrp import wrp_som
from ..som.wrp_coverage import visiting_region
from ..tspn.model import TSPN


def method_decoupled(problem, *, time_limit=None, seed=None, threads=None, tsp_method: str = "highs-bc",
                      placement: str = "ka", verbose: bool = False, **options):
    """A2's reference: sensing locations for range d, then the optimal TSP through them.

    ``placement="ka"`` (default) is Kazazakis & Argyros's placement as A2 uses it, one location
    per piece of the split convex partition; ``"set-cover"`` keeps a greedy set cover of them
    (fewer locations, a shorter reference; see
    :func:`~formulations.geometry.partition.sensing_locations`).
    """


    if placement not in ("ka", "set-cover"):
        raise ValueError(f"placement must be 'ka' or 'set-cover', got {placement!r}")
    goals = sensing_locations(problem.map, problem.visibility_range, reduce=placement == "set-cover")
    start = problem.start_point
    if start is not None:
        goals = np.vstack([start, goals[~np.all(goals == start, axis=1)]])
    if len(goals) == 1:
        return problem._finish(goals[:1], goals, "decoupled: one sensing location (no TSP needed)")
    tsp = MultiGoalTour(problem.map, goals, start=0 if start is not None else None)
    r = solve(tsp, tsp_method, time_limit=time_limit, seed=seed, threads=threads, verbose=verbose, **options)
    if not r.status.has_solution:
        return Result(Status.NO_SOLUTION if r.status is not Status.ERROR else Status.ERROR,
                      message=f"decoupled: the TSP through {len(goals)} sensing locations ended "
                              f"{r.status.name}: {r.message}", raw=r)
    gap = r.gap
    msg = (f"decoupled: {len(goals)} sensing locations, TSP by {tsp_method} {r.status.name} "
           f"length {r.objective:.6g}, TSP bound {r.bound if r.bound is None else round(r.bound, 6)}"
           f"{'' if gap is None else f', TSP gap {100 * gap:.3g} %'} (a bound for that TSP only, "
           f"not for the watchman route)")
    # the TSP's bound is not a bound of the d-WRP: Result.bound stays None
    return problem._finish(r.solution.polyline, goals, msg, raw=r)


def method_cover_tspn(problem, *, time_limit=None, seed=None, threads=None, max_edge=None, shrink: float = 0.9,
                       resolution=None, tspn_method: str = "gtsp-lkh", verbose: bool = False, **options):
    """A4's reduction: a convex cover set of diameter d as TSPN goals, solved by the TSPN method
    ``tspn_method`` (default: the sampled GTSP by LKH)."""
    cover = problem.cover_set(max_edge)
    # each convex polygon is replaced by the hull of at most four of its vertices (the extreme
    # ones in x and y), shrunk about its centroid: still convex and inside the polygon, so any
    # point of it sees the whole polygon; its samples (its vertices) stay off the map boundary
    regions = tuple(visiting_region(p, shrink) for p in cover.polygons)
    if len(regions) == 1:
        c = np.asarray(regions[0].centroid.coords[0])
        return problem._finish(c[None], c[None], "cover-tspn: one convex cover polygon, visited at its centroid")
    if resolution is None:
        resolution = 2.0 * max(float(max(shapely.length(regions))), 1e-9)  # vertices of each polygon only
    p = TSPN(problem.map, regions, start=problem.start)
    if tspn_method == "gtsp-lkh":
        options.setdefault("runs", 1)         # LKH's RUNS and MAX_TRIALS: one run of 100 trials keeps
        options.setdefault("max_trials", 100)  # the Noon–Bean ATSP of ~10^3 nodes at seconds
    r = solve(p, tspn_method, time_limit=time_limit, seed=seed, threads=threads, resolution=resolution,
              verbose=verbose, **options)
    if not r.status.has_solution:
        return Result(r.status, message=f"cover-tspn: the TSPN of {len(regions)} cover polygons ended "
                                        f"{r.status.name}: {r.message}", raw=r)
    msg = f"cover-tspn: {len(regions)} convex cover polygons on {cover.mesh.n_triangles} triangles; {r.message}"
    return problem._finish(r.solution.path, r.solution.points, msg, raw=r)


def method_som_wrp(problem, *, time_limit=None, seed=None, threads=None, max_edge=None, max_epochs=None,
                    patch: bool = True, simplify: bool = True, coverage: str = "reach",
                    probe_edge: float | None = None):
    """A2's d-WRP SOM: visible-area initialisation, three-phase adaptation; ring coverage by the
    sound probe-mesh rule (``coverage="reach"``, default) or A2's cover set (``"cover-set"``)."""
    if coverage not in ("cover-set", "visibility", "reach"):
        raise ValueError(f"coverage must be 'cover-set', 'visibility' or 'reach', got {coverage!r}")
    return wrp_som(problem, time_limit=time_limit, seed=seed, max_edge=max_edge, max_epochs=max_epochs,
                    patch=patch, simplify=simplify, coverage=coverage, probe_edge=probe_edge)
