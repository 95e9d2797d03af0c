"""Seeded generators of polygonal maps (rooms, corridors, random obstacles) and of goal sets.

Maps are returned as plain data, ``{"border": [[x, y], ...], "holes": [[[x, y], ...], ...],
"name": ...}`` in metres (the shape :func:`instances.polygon_maps.read_polygon_map` returns); build
the validated map with ``formulations.geometry.PolygonMap.from_dict``.  Obstacles may touch each
other or the border: the map merges them.  Every generator takes ``seed``: the same seed gives the
same map.

Sensing locations for a visibility range ``ρ`` (the thesis's ``map_ρ`` goal sets) need the convex
partition, which lives with the geometry: ``formulations.geometry.sensing_locations``.

References
----------
Faigl 2013, A1 §5 and Table 1 (digest §1.5): benchmark maps of rooms, corridors (real buildings)
and artificial maps with many obstacles (``potholes``, ``dense``).
"""

from __future__ import annotations

import math

import numpy as np
import shapely

__all__ = ["rooms_map", "corridors_map", "random_obstacles_map", "uniform_goals"]


def _rect(x0, y0, x1, y1):
    return [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]


def _check_positive(**kw):
    for k, v in kw.items():
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, float, np.integer, np.floating)):
            raise TypeError(f"{k} must be a number, got {v!r}")
        if not (math.isfinite(v) and v > 0):
            raise ValueError(f"{k} must be a positive finite number, got {v!r}")


#: most cells (rooms, corridors, obstacles) a generator builds: beyond, a map is too large to use
MAX_CELLS = 100_000


def _check_count(**kw):
    for k, v in kw.items():
        if isinstance(v, (bool, np.bool_)) or not isinstance(v, (int, np.integer)):
            raise TypeError(f"{k} must be an integer, got {v!r}")
        if not 1 <= v <= MAX_CELLS:
            raise ValueError(f"{k} = {v} must be in 1..{MAX_CELLS}")


def rooms_map(rows: int = 3, cols: int = 3, room_size: float = 5.0, wall: float = 0.2, door: float = 1.0,
              seed: int | None = None) -> dict:
    """A ``rows`` x ``cols`` grid of square rooms separated by walls of thickness ``wall``, with one
    door of width ``door`` at a random place in every wall between two rooms.

    Examples
    --------
    >>> d = rooms_map(2, 2, seed=0)
    >>> d["name"], len(d["border"]), len(d["holes"]) > 0
    ('rooms_2x2', 4, True)
    """
    _check_count(rows=rows, cols=cols)
    _check_positive(room_size=room_size, wall=wall, door=door)
    if rows * cols > MAX_CELLS:
        raise ValueError(f"rows x cols = {rows * cols} rooms: too large (at most {MAX_CELLS})")
    if door >= room_size - 2 * wall:
        raise ValueError(f"door = {door} does not fit in a room of size {room_size}")
    rng = np.random.default_rng(seed)
    W, H = cols * room_size, rows * room_size
    holes = []
    h = wall / 2
    for c in range(1, cols):  # vertical walls at x = c * room_size, one door per room
        x = c * room_size
        for r in range(rows):
            y0, y1 = r * room_size, (r + 1) * room_size
            d0 = rng.uniform(y0 + wall, y1 - wall - door)
            if d0 - y0 > 1e-9:
                holes.append(_rect(x - h, y0, x + h, d0))
            holes.append(_rect(x - h, d0 + door, x + h, y1))
    for r in range(1, rows):
        y = r * room_size
        for c in range(cols):
            x0, x1 = c * room_size, (c + 1) * room_size
            d0 = rng.uniform(x0 + wall, x1 - wall - door)
            holes.append(_rect(x0, y - h, d0, y + h))
            holes.append(_rect(d0 + door, y - h, x1, y + h))
    return {"border": _rect(0, 0, W, H), "holes": holes, "name": f"rooms_{rows}x{cols}"}


def corridors_map(length: float = 20.0, corridors: int = 4, corridor_width: float = 1.5, block: float = 2.0,
                  gap: float = 1.5) -> dict:
    """A serpentine of ``corridors`` parallel corridors of width ``corridor_width`` separated by
    blocks of thickness ``block``; consecutive corridors connect through a gap of width ``gap`` at
    alternate ends (deterministic).

    Examples
    --------
    >>> d = corridors_map(corridors=3)
    >>> len(d["holes"])
    2
    """
    _check_count(corridors=corridors)
    _check_positive(length=length, corridor_width=corridor_width, block=block, gap=gap)
    if gap >= length:
        raise ValueError(f"gap = {gap} must be shorter than length = {length}")
    H = corridors * corridor_width + (corridors - 1) * block
    holes = []
    for k in range(corridors - 1):
        y0 = (k + 1) * corridor_width + k * block
        if k % 2 == 0:
            holes.append(_rect(0, y0, length - gap, y0 + block))
        else:
            holes.append(_rect(gap, y0, length, y0 + block))
    return {"border": _rect(0, 0, length, H), "holes": holes, "name": f"corridors_{corridors}"}


def random_obstacles_map(width: float = 20.0, height: float = 20.0, obstacles: int = 20, min_radius: float = 0.5,
                         max_radius: float = 1.5, clearance: float = 0.3, seed: int | None = None,
                         max_tries: int = 10000) -> dict:
    """A rectangle with up to ``obstacles`` random convex polygons (3–8 corners on a circle of
    random radius), kept ``clearance`` apart from each other and from the border (like the
    thesis's artificial ``potholes`` and ``dense`` maps).

    Examples
    --------
    >>> d = random_obstacles_map(obstacles=5, seed=1)
    >>> len(d["holes"])
    5
    """
    _check_count(obstacles=obstacles)
    if isinstance(max_tries, (bool, np.bool_)) or not isinstance(max_tries, (int, np.integer)) \
            or not 1 <= max_tries <= 10 ** 7:
        raise ValueError(f"max_tries must be an integer in 1..10^7, got {max_tries!r}")
    _check_positive(width=width, height=height, min_radius=min_radius, max_radius=max_radius)
    if isinstance(clearance, (bool, np.bool_)) or not (isinstance(clearance, (int, float, np.integer, np.floating))
                                                         and math.isfinite(clearance) and clearance >= 0):
        raise ValueError(f"clearance must be a non-negative finite number, got {clearance!r}")
    if min_radius > max_radius:
        raise ValueError(f"min_radius = {min_radius} exceeds max_radius = {max_radius}")
    rng = np.random.default_rng(seed)
    placed: list = []
    holes = []
    tries = 0
    while len(holes) < obstacles and tries < max_tries:
        tries += 1
        r = rng.uniform(min_radius, max_radius)
        c = rng.uniform([r + clearance, r + clearance], [width - r - clearance, height - r - clearance])
        k = int(rng.integers(3, 9))
        ang = np.sort(rng.uniform(0, 2 * np.pi, k))
        pts = c + r * np.column_stack([np.cos(ang), np.sin(ang)])
        poly = shapely.Polygon(pts)
        if not poly.is_valid or poly.area < 0.2 * r * r:
            continue
        if any(poly.distance(p) < clearance for p in placed):
            continue
        placed.append(poly)
        holes.append(np.round(pts, 6).tolist())
    return {"border": _rect(0, 0, width, height), "holes": holes, "name": f"random_{len(holes)}_{seed}"}


def uniform_goals(map, n: int, seed: int | None = None, margin: float = 0.0) -> np.ndarray:
    """``n`` goals uniformly distributed in the free space of ``map`` (any object with a shapely
    ``free_space``, e.g. a ``PolygonMap``), seeded.

    Examples
    --------
    >>> from formulations.geometry import PolygonMap
    >>> g = uniform_goals(PolygonMap.from_dict(rooms_map(2, 2, seed=0)), 5, seed=3)
    >>> g.shape
    (5, 2)
    """
    if n < 0:
        raise ValueError(f"n must be >= 0, got {n}")
    return map.random_free_points(n, seed=seed, margin=margin)
