"""Routes among obstacles for the watchman route: the closed tour through sensing locations, geodesic detours,
rotation to the start, patching uncovered parts and repairs into free space."""

from __future__ import annotations

import numpy as np
import shapely
import shapely.affinity

from solvers import Result, Status

from ..common.polylines import closed_polyline, drop_repeats, polyline_length
from ..geometry.visibility_graph import minplus, pairwise
from .solution import WatchmanTour


def tour(problem, polyline, nodes=None) -> WatchmanTour:
    """A :class:`WatchmanTour` of this instance from a closed polyline."""
    poly = drop_repeats(closed_polyline(polyline))
    if len(poly) == 2 and np.array_equal(poly[0], poly[1]):
        poly = poly[:1]
    return WatchmanTour(poly, problem.map, problem.visibility_range,
                        None if nodes is None else np.asarray(nodes, dtype=float).reshape(-1, 2))


def geodesics(problem, points):
    return problem.visibility_graph.point_paths(np.asarray(points, dtype=float).reshape(-1, 2))


def with_detours(problem, polyline: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Insert an out-and-back shortest-path detour to each target from the route vertex
    geodesically nearest to it (coverage can only grow).

    Geodesic distances from the few targets to the many route vertices come from the
    visibility graph (target → graph node, then node → vertex when visible, or target → vertex
    directly), without the all-pairs matrix of the route vertices."""
    route = drop_repeats(closed_polyline(polyline))
    body = route[:-1] if len(route) > 1 else route
    targets = np.asarray(targets, dtype=float).reshape(-1, 2)
    if not len(targets):
        return route
    vg = problem.visibility_graph
    nt, nb = len(targets), len(body)
    direct = problem.map.segment_free(np.repeat(targets, nb, axis=0), np.tile(body, (nt, 1))).reshape(nt, nb)
    dist = np.where(direct, pairwise(targets, body), np.inf)
    if vg.n_nodes:
        to_nodes = vg.point_paths(targets).to_nodes                      # (nt, K)
        e_bn = np.where(vg.visible(body), pairwise(body, vg.nodes), np.inf)  # (nb, K)
        dist = np.minimum(dist, minplus(to_nodes, e_bn.T)[0])
    at = dist.argmin(axis=1)
    pieces = []
    for v in range(nb):
        pieces.append(body[v:v + 1])
        for k in np.flatnonzero(at == v):
            out = vg.shortest_path(body[v], targets[k])[1]
            pieces.append(out[1:])
            pieces.append(out[::-1][1:])
    new = np.vstack(pieces)
    return drop_repeats(closed_polyline(new))


def rotate_to_start(problem, polyline: np.ndarray) -> np.ndarray:
    """Make the route begin at ``start`` (rotating it, or with a detour to the start)."""
    route = drop_repeats(closed_polyline(polyline))
    if problem.start is None:
        return route
    s = problem.start_point
    hit = np.flatnonzero(np.all(route == s, axis=1))
    if not hit.size:
        route = problem._with_detours(route, s[None])
        hit = np.flatnonzero(np.all(route == s, axis=1))
    body = route[:-1] if len(route) > 1 else route
    k = int(hit[0]) % len(body)
    body = np.roll(body, -k, axis=0)
    return closed_polyline(body) if len(body) > 1 else body


#: rounds of :func:`patch` with one cover polygon per uncovered piece before it takes them all (4: the
#: patch's whole budget before, so every route it covered then is patched the same way)
ONE_POLYGON_ROUNDS = 4


def patch(problem, tour: WatchmanTour, max_rounds: int = 12, deadline=None) -> tuple[WatchmanTour, str, bool]:
    """Detour to the cover polygon of every uncovered piece until the route verifies.

    For each uncovered piece (largest first, until the rest is below half the tolerance) the
    target is a point inside a convex cover polygon (diameter ``≤ d``) of a mesh triangle the
    piece overlaps most: from that point the whole polygon is d-visible.  After
    :data:`ONE_POLYGON_ROUNDS` such rounds (a route far from covering, e.g. a SOM ring after a few
    epochs: 76, 34, 7.0, 1.7, 0.48 m² uncovered on potholes at d = 2 m, tolerance 0.37 m²) every
    piece gets the cover polygons of *all* the mesh triangles it overlaps, so each such piece is
    covered after the round (routes that the first rounds cover are patched as before).

    Returns ``(tour, note, complete)``; ``complete`` is False when ``deadline`` (a
    :class:`solvers.Deadline`) passed before the route's coverage was measured in full, so the
    route is not known to cover ``W``.
    """
    cover = problem.cover_set()
    mesh = cover.mesh
    polys = cover.polygons
    added = 0
    for round_ in range(max_rounds):
        if deadline is not None and deadline.passed():
            return tour, _patched(added), False
        uncovered, _ = problem.uncovered_region(tour.polyline, deadline=deadline)
        if deadline is not None and deadline.passed():  # the measurement may have been cut short
            return tour, _patched(added), False
        allowed = problem.coverage_tolerance * problem.map.area
        if uncovered.area <= allowed:
            break
        pieces = sorted([g for g in getattr(uncovered, "geoms", [uncovered]) if g.area > 0],
                        key=lambda g: -g.area)
        rest = float(uncovered.area)
        targets, chosen = [], set()
        for g in pieces:
            if rest <= 0.5 * allowed:
                break
            rest -= g.area
            tri_idx = mesh._tree().query(g, predicate="intersects")
            if not len(tri_idx):
                continue
            ov = shapely.area(shapely.intersection(shapely.polygons(mesh.triangles[tri_idx]), g))
            tris = tri_idx[ov > 0] if round_ >= ONE_POLYGON_ROUNDS else [tri_idx[int(np.argmax(ov))]]
            for t in tris:
                j = int(cover.covering[int(t)][0])
                if j not in chosen:
                    chosen.add(j)
                    targets.append(np.asarray(polys[j].centroid.coords[0]))  # inside: the polygon is convex
        if not targets:
            break
        added += len(targets)
        tour = problem.tour(problem._rotate_to_start(problem._with_detours(tour.polyline, np.array(targets))), tour.nodes)
    return tour, _patched(added), True


def _patched(added: int) -> str:
    return f"; patched with {added} detour(s) to cover polygons of uncovered triangles" if added else ""


def repair_free(problem, polyline: np.ndarray) -> tuple[np.ndarray, int]:
    """Replace every segment that is not collision-free (a rounding error at an obstacle
    corner) by the exact shortest path between its end points."""
    route = drop_repeats(polyline)
    if len(route) < 2:
        return route, 0
    ok = problem.map.segment_free(route[:-1], route[1:])
    if ok.all():
        return route, 0
    pieces = [route[:1]]
    for i in range(len(route) - 1):
        if ok[i]:
            pieces.append(route[i + 1:i + 2])
        else:
            pieces.append(problem._geodesics(route[i:i + 2]).path(0, 1)[1:])
    return np.vstack(pieces), int((~ok).sum())


def finish(problem, polyline, nodes, message: str, bound=None, raw=None, patch: bool = True,
           deadline=None, covers_by_construction: bool = False) -> Result:
    """The method's answer from a closed polyline: segments repaired into free space, rotated to the
    start, patched until it covers ``W`` (:func:`patch`).

    When ``deadline`` (a :class:`solvers.Deadline`) passes before the coverage of the route is
    known, the answer is FEASIBLE with termination ``"time_limit"`` if the route covers ``W`` by
    construction (``covers_by_construction``: it passes through every sensing location, or every
    cover polygon; :meth:`WatchmanRoute.verify` still measures it), else ``NO_SOLUTION`` with
    termination ``"time_limit"`` (the unchecked route in ``raw["unverified_route"]``): a FEASIBLE
    status promises a route that verifies."""
    polyline, repaired = problem._repair_free(closed_polyline(polyline))
    if repaired:
        message += f"; {repaired} segment(s) replaced by exact shortest paths"
    tour = problem.tour(problem._rotate_to_start(polyline), nodes)
    if patch:
        tour, note, complete = problem._patch(tour, deadline=deadline)
        message += note
        if not complete and covers_by_construction:
            return Result(Status.FEASIBLE, solution=tour, bound=bound, raw=raw, termination="time_limit",
                          message=f"{message}; the time limit ({deadline.time_limit:g} s) cut the coverage "
                                  f"check and patch (the route covers W by construction)")
        if not complete:
            limit = deadline.time_limit
            return Result(Status.NO_SOLUTION, termination="time_limit",
                          raw={"unverified_route": tour.polyline, "inner": raw},
                          message=f"{message}; the time limit ({limit:g} s) cut the coverage check of the route "
                                  f"({polyline_length(tour.polyline):.6g} m) before it was shown to cover W")
    termination = "time_limit" if deadline is not None and deadline.passed() else ""
    if termination:
        message += f"; the time limit ({deadline.time_limit:g} s) cut the search short"
    return Result(Status.FEASIBLE, solution=tour, bound=bound, message=message, raw=raw, termination=termination)
