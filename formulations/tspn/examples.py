"""Generators of TSPN instances: A4-style goal regions on the mesh of a map, A4's potholes_2-A setting,
random regions in a map."""

from __future__ import annotations

import numpy as np

from ..common.regions import Disk
from ..geometry.mesh import convex_cover_set, triangulate
from ..geometry.polygon_map import two_holes_map
from .model import TSPN

_COVERS: dict = {}


def a4_goals(map, n: int, diameter: float = 2.0, seed: int | None = None, overlapping: float = 0.15,
             max_edge: float | None = None) -> tuple:
    r"""``n`` convex goal regions built on a triangular mesh of ``map``, as A4 builds its problems.

    The candidates are the polygons of the convex cover set (:func:`~formulations.geometry.mesh.
    convex_cover_set`) of a mesh of ``W`` with triangle edges ``≤ max_edge`` (default ``d / 2``):
    convex unions of mesh triangles whose vertices are all closer than ``d = diameter`` (A4 §6.1:
    "map_d-variant means all vertices of each goal are closer than d").  The large, fat ones are
    kept (diameter ``≥ d/2`` and area ``≥ D²/4`` for the enclosing circle's diameter ``D``; no
    slivers); a random first goal, then the candidate farthest from the
    goals chosen so far (distance scaled by a random factor in [0.8, 1]), spread the goals over
    the map; the last ``round(overlapping · n)`` goals overlap an earlier goal (A4's goals "may
    overlap").  Every goal lies in the free space.  Seeded: the same seed gives the same goals.

    Parameters
    ----------
    map : PolygonMap
    n : int
        Number of goals (≥ 1).
    diameter : float
        ``d`` in map units (metres), > 0.
    seed : int, optional
    overlapping : float
        Fraction of goals that overlap another goal, in [0, 1).
    max_edge : float, optional
        Longest mesh edge (default ``d / 2``).

    Returns
    -------
    tuple of shapely Polygon

    Raises
    ------
    ValueError
        ``n < 1``, a non-positive ``diameter``, ``overlapping`` outside [0, 1), or fewer candidate
        polygons than ``n``.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> m = PolygonMap.rectangle(6, 6, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]])
    >>> goals = a4_goals(m, 4, diameter=2.0, seed=1)
    >>> len(goals), all(m.free_space.buffer(1e-9).covers(g) for g in goals)
    (4, True)

    References
    ----------
    J. Faigl, V. Vonásek, L. Přeučil, RAS 2013 (A4) §6.1 and Fig. 7; the cover set of A2 §3.5
    (digest_003.md §5, §3).
    """
    import shapely


    if not (isinstance(n, (int, np.integer)) and n >= 1):
        raise ValueError(f"n must be an integer >= 1, got {n!r}")
    if not (isinstance(diameter, (int, float, np.floating, np.integer)) and diameter > 0):
        raise ValueError(f"diameter must be positive, got {diameter!r}")
    if not 0 <= overlapping < 1:
        raise ValueError(f"overlapping must be in [0, 1), got {overlapping!r}")
    edge = diameter / 2.0 if max_edge is None else max_edge
    key = (id(map), float(diameter), float(edge))
    hit = _COVERS.get(key)
    if hit is None or hit[0] is not map:
        if len(_COVERS) >= 8:
            _COVERS.pop(next(iter(_COVERS)))
        hit = _COVERS[key] = (map, convex_cover_set(triangulate(map, max_edge=edge), diameter))
    polys = list(hit[1].polygons)
    verts = [np.asarray(p.exterior.coords) for p in polys]
    diam = np.array([np.linalg.norm(v[:, None] - v[None], axis=2).max() for v in verts])
    # fat goals (area / (enclosing circle diameter)^2 >= 0.25: a square is 0.5, a sliver near 0)
    fat = shapely.area(np.array(polys, dtype=object)) / (2 * shapely.minimum_bounding_radius(np.array(polys, dtype=object))) ** 2
    cand = np.flatnonzero((diam >= diameter / 2.0) & (fat >= 0.25))
    if len(cand) < 2 * n:
        cand = np.flatnonzero(diam >= diameter / 2.0)
    if len(cand) < 2 * n:
        cand = np.arange(len(polys))
    if len(cand) < n:
        raise ValueError(f"the cover set has {len(cand)} polygons, fewer than n = {n}")
    rng = np.random.default_rng(seed)
    cents = np.asarray([polys[i].centroid.coords[0] for i in cand])
    n_over = int(round(overlapping * n)) if n >= 4 else 0
    chosen = [int(rng.integers(len(cand)))]
    while len(chosen) < n - n_over:
        d = np.linalg.norm(cents[:, None, :] - cents[chosen][None], axis=2).min(axis=1)
        score = d * rng.uniform(0.8, 1.0, len(cand))
        score[chosen] = -np.inf
        chosen.append(int(np.argmax(score)))
    goals = [int(cand[i]) for i in chosen]
    # the overlapping goals: any polygon of the cover set of diameter >= d/2 sharing 10-60 % of
    # the smaller one's area with a goal chosen above (else any overlap, else any polygon)
    pool = np.flatnonzero(diam >= diameter / 2.0)
    geoms = np.array(polys, dtype=object)
    areas = shapely.area(geoms)
    while len(goals) < n:
        base = goals[int(rng.integers(n - n_over))]
        share = shapely.area(shapely.intersection(geoms[pool], geoms[base])) / np.minimum(areas[pool], areas[base])
        fresh = ~np.isin(pool, goals)
        ok = pool[fresh & (share > 0.1) & (share < 0.6)]
        if ok.size == 0:
            ok = pool[fresh & (share > 1e-9) & (share < 1 - 1e-9)]
        if ok.size == 0:
            ok = np.setdiff1d(np.arange(len(polys)), goals)
        goals.append(int(rng.choice(ok)))
    return tuple(polys[i] for i in goals)


def a4_potholes_2a(map) -> "TSPN":
    """A deterministic ``potholes_2-A``-like problem (A4 Table 2: n = 13 convex goals of diameter
    below d = 2 m in the potholes map, no start): :func:`a4_goals` with seed 2.

    The thesis's goal files are not published with it (its URL is dead), so the goals differ from
    A4's; the map, n and d are the same.

    Examples
    --------
    Building the mesh and its cover set takes about 2 s, so this example is not run as a doctest
    (``tests/formulations/test_tspn.py`` runs it):

    >>> from instances import shared_instances_dir                            # doctest: +SKIP
    >>> from formulations.geometry import PolygonMap                          # doctest: +SKIP
    >>> p = a4_potholes_2a(PolygonMap.read(shared_instances_dir() / "polygon_maps" / "potholes.txt"))  # doctest: +SKIP
    >>> p.n, p.all_convex                                                      # doctest: +SKIP
    (13, True)
    >>> r = p.solve("som-alternate", seed=1)                                   # doctest: +SKIP
    """
    return TSPN(map=map, regions=a4_goals(map, 13, diameter=2.0, seed=2))


def random_regions_in_map(map, n: int, size: float = 1.0, seed: int | None = None, max_tries: int = 10_000):
    """``n`` random convex goal regions (boxes and triangles of diameter about ``size``) lying in the
    free space of ``map`` (A4-style safari goals), seeded.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> regs = random_regions_in_map(PolygonMap.rectangle(10, 10), 4, seed=1)
    >>> len(regs), all(r.area > 0 for r in regs)
    (4, True)
    """
    from shapely.geometry import Polygon, box

    rng = np.random.default_rng(seed)
    out = []
    for _ in range(max_tries):
        if len(out) == n:
            break
        (x, y), = map.random_free_points(1, seed=int(rng.integers(2 ** 31)))
        a, b = rng.uniform(0.25, 0.5, 2) * size
        if len(out) % 3 == 2:
            t = rng.uniform(0, 2 * np.pi)
            reg = Polygon([(x + a * np.cos(t + k * 2.1), y + a * np.sin(t + k * 2.1)) for k in range(3)])
        else:
            reg = box(x - a, y - b, x + a, y + b)
        if map.free_space.covers(reg):
            out.append(reg)
    if len(out) < n:
        raise ValueError(f"could not place {n} regions of size {size} in the map")
    return tuple(out)


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    from shapely.geometry import box


    out = []
    for s in range(1 if quick else 3):
        c = np.random.default_rng(s).uniform(0, 10, (5, 2))
        out.append((f"tspn-s{s}", TSPN(regions=tuple(Disk((float(x), float(y)), 0.7) for x, y in c),
                                       start=(0.0, 0.0))))
    # region goals among obstacles (A4): the SOM rules, the reference and the sampled GTSP in a map
    out.append(("tspn-map", TSPN(map=two_holes_map(), start=(0.2, 5.8),
                                 regions=(box(0.5, 0.5, 1.5, 1.5), box(8, 4.5, 9, 5.5), box(4.5, 2.5, 5.5, 3.5),
                                          box(8.5, 0.5, 9.5, 1.2)))))
    return out
