"""The methods of :class:`WatchmanRoute`: A2's decoupled reference, A4's cover set as TSPN goals, A2's SOM.

Time limits: each method keeps a :class:`solvers.Deadline` for the whole call.  The inner solve
(TSP, TSPN, SOM) gets :data:`INNER_SHARE` of what is left, the rest is for the coverage patch and
the verification; a stage that finds the deadline passed stops (the inner solve returns its best
so far; the patch stops measuring) and the answer says so (termination ``"time_limit"``).  A route
whose coverage could not be checked in time is not FEASIBLE: the method answers NO_SOLUTION.
"""

from __future__ import annotations

import numpy as np
import shapely
import shapely.affinity

from solvers import Result, Status, solve
from solvers.solving import Deadline

from ..geometry.partition import sensing_locations
from ..multigoal import MultiGoalTour
from ..som.wrp import wrp_som
from ..som.wrp_coverage import visiting_region
from ..tspn.model import TSPN

#: the share of the remaining time limit an inner solve gets (the rest: patch and verification)
INNER_SHARE = 0.6


def inner_limit(deadline: Deadline) -> float | None:
    """Seconds for an inner solve: :data:`INNER_SHARE` of what is left (None without a limit)."""
    left = deadline.remaining()
    return None if left is None else max(1e-3, INNER_SHARE * left)


def out_of_time(deadline: Deadline, stage: str) -> Result:
    """NO_SOLUTION for a limit that passed before any route existed."""
    return Result(Status.NO_SOLUTION, termination="time_limit",
                  message=f"{stage} took the whole time limit ({deadline.time_limit:g} s); no route yet")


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
    deadline = Deadline(time_limit)
    goals = sensing_locations(problem.map, problem.visibility_range, reduce=placement == "set-cover")
    problem.cover_set()  # the route's patch and verify() need it: built now, so the TSP's share counts it
    if deadline.passed():
        return out_of_time(deadline, "decoupled: the sensor placement and the convex cover set")
    start = problem.start_point
    if start is not None:
        goals = np.vstack([start, goals[~np.all(goals == start, axis=1)]])
    if len(goals) == 1:
        return problem._finish(goals[:1], goals, "decoupled: one sensing location (no TSP needed)", deadline=deadline,
                               covers_by_construction=True)
    tsp = MultiGoalTour(problem.map, goals, start=0 if start is not None else None)
    r = solve(tsp, tsp_method, time_limit=inner_limit(deadline), seed=seed, threads=threads, verbose=verbose,
              **options)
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
    out = problem._finish(r.solution.polyline, goals, msg, raw=r, deadline=deadline, covers_by_construction=True)
    if r.termination == "time_limit" and out.status is Status.FEASIBLE and not out.termination:
        out.termination = "time_limit"
        out.message += f"; the time limit ({time_limit:g} s) stopped the TSP before it was proven"
    return out


def method_cover_tspn(problem, *, time_limit=None, seed=None, threads=None, max_edge=None, shrink: float = 0.9,
                       resolution=None, tspn_method: str = "gtsp-lkh", verbose: bool = False, **options):
    """A4's reduction: a convex cover set of diameter d as TSPN goals, solved by the TSPN method
    ``tspn_method`` (default: the sampled GTSP by LKH)."""
    deadline = Deadline(time_limit)
    cover = problem.cover_set(max_edge)
    if deadline.passed():
        return out_of_time(deadline, "cover-tspn: the mesh and its convex cover set")
    # each convex polygon is replaced by the hull of at most four of its vertices (the extreme
    # ones in x and y), shrunk about its centroid: still convex and inside the polygon, so any
    # point of it sees the whole polygon; its samples (its vertices) stay off the map boundary
    regions = tuple(visiting_region(p, shrink) for p in cover.polygons)
    if len(regions) == 1:
        c = np.asarray(regions[0].centroid.coords[0])
        return problem._finish(c[None], c[None], "cover-tspn: one convex cover polygon, visited at its centroid",
                               deadline=deadline, covers_by_construction=True)
    if resolution is None:
        resolution = 2.0 * max(float(max(shapely.length(regions))), 1e-9)  # vertices of each polygon only
    p = TSPN(problem.map, regions, start=problem.start)
    if tspn_method == "gtsp-lkh":
        options.setdefault("runs", 1)         # LKH's RUNS and MAX_TRIALS: one run of 100 trials keeps
        options.setdefault("max_trials", 100)  # the Noon–Bean ATSP of ~10^3 nodes at seconds
    r = solve(p, tspn_method, time_limit=inner_limit(deadline), seed=seed, threads=threads, resolution=resolution,
              verbose=verbose, **options)
    if not r.status.has_solution:
        return Result(r.status, termination=r.termination,
                      message=f"cover-tspn: the TSPN of {len(regions)} cover polygons ended "
                              f"{r.status.name}: {r.message}", raw=r)
    msg = f"cover-tspn: {len(regions)} convex cover polygons on {cover.mesh.n_triangles} triangles; {r.message}"
    out = problem._finish(r.solution.path, r.solution.points, msg, raw=r, deadline=deadline,
                          covers_by_construction=True)
    if r.termination == "time_limit" and out.status is Status.FEASIBLE and not out.termination:
        out.termination = "time_limit"
        out.message += f"; the time limit ({time_limit:g} s) stopped the TSPN search"
    return out


def method_som_wrp(problem, *, time_limit=None, seed=None, threads=None, max_edge=None, max_epochs=None,
                    patch: bool = True, simplify: bool = True, coverage: str = "reach",
                    probe_edge: float | None = None):
    """A2's d-WRP SOM: visible-area initialisation, three-phase adaptation; ring coverage by the
    sound probe-mesh rule (``coverage="reach"``, default; this project's rule, not A2's) or A2's
    own cover-set rule (``"cover-set"``).  The SOM gets :data:`INNER_SHARE` of the time limit;
    its ring is then patched here (detours to the cover polygons of what it leaves uncovered)
    within the limit."""
    if coverage not in ("cover-set", "visibility", "reach"):
        raise ValueError(f"coverage must be 'cover-set', 'visibility' or 'reach', got {coverage!r}")
    deadline = Deadline(time_limit)
    problem.cover_set(max_edge)
    if deadline.passed():
        return out_of_time(deadline, "som-wrp: the mesh and its convex cover set")
    # the SOM without its own patch; the route is patched here, within the deadline
    r = wrp_som(problem, time_limit=inner_limit(deadline), seed=seed, max_edge=max_edge, max_epochs=max_epochs,
                patch=False, simplify=simplify, coverage=coverage, probe_edge=probe_edge)
    if not patch or not r.status.has_solution:
        return r
    som_stopped = "time limit after" in r.message
    tour, note, complete = problem._patch(r.solution, deadline=deadline)
    if not complete:
        return Result(Status.NO_SOLUTION, termination="time_limit",
                      raw={"unverified_route": tour.polyline, **r.raw},
                      message=f"{r.message}{note}; the time limit ({time_limit:g} s) cut the coverage check of "
                              f"the route before it was shown to cover W")
    out = Result(Status.FEASIBLE, solution=tour, message=r.message + note, raw=r.raw)
    if som_stopped or deadline.passed():
        out.termination = "time_limit"
        out.message += f"; the time limit ({time_limit:g} s) stopped the SOM before the ring covered W"
    return out
