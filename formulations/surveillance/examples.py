"""Scenarios of the surveillance family: A7's square, a Charles-Square analogue, A8's rectangle and park.

None of the thesis's coordinates are published.  ``a7_square``'s side of 50 m is **inferred**: with
A7's printed ``S = diag(s² η², τ²)`` the last leg of length ``r`` adds a longitudinal deviation
``η r`` while the previous leg's error shrinks by ``e^{-r/ρ}``, balanced at ``r = a e^{-r/ρ}``; A7's
optimum ``r = 19 m`` then gives ``a ≈ 49 m``.  So the 19 m optimum is used to set the side and is
not an independent reproduction; the other A7 numbers (the > 2× lower ``E_max``, +30 % length,
``E_max = 1.94 m``) are.  Charles Square (A7: 14 goals; A8: 5 goals in a park map) and A8's
landmarks are analogues: generated here, and named so.
"""

from __future__ import annotations

import time

import numpy as np

from solvers import solve

from ..geometry.polygon_map import PolygonMap
from .covariance import LandmarkMap, NoiseModel
from .model import SurveillanceTour

__all__ = ["a7_square", "charles_square_analogue", "a8_rectangle", "a8_park_analogue", "suite_examples",
           "method_runs", "summarise_runs", "METHODS", "A7_NOISE", "A8_MMP5_NOISE", "A8_P3AT_NOISE"]

#: A7 §V outdoor parameters, with A7's printed S = diag(s² η², τ²)
A7_NOISE = NoiseModel(odometry=0.1, heading=0.1, landmark_distance=20.0, odometry_power=2)
#: A8 §V-B (MMP5 indoors): ρ = 7, η = 0.05, τ = 0.01, A8's S = diag(s η², τ²)
A8_MMP5_NOISE = NoiseModel(odometry=0.05, heading=0.01, landmark_distance=7.0, odometry_power=1)
#: A8 §V-A (P3AT, Charles Square): ρ = 15, τ = 0.001, ε = 0.05
A8_P3AT_NOISE = NoiseModel(odometry=0.05, heading=0.001, landmark_distance=15.0, odometry_power=1)


def a7_square(perimeter_radius: float = 19.0, waypoints_per_goal: int = 48, side: float = 50.0,
              noise: NoiseModel = A7_NOISE) -> SurveillanceTour:
    """A7's *square* scenario: four goals on a square (side inferred, see the module docstring).

    Examples
    --------
    >>> a7_square().n
    4
    """
    g = side * np.array([[0, 0], [1, 0], [1, 1], [0, 1]], dtype=float)
    return SurveillanceTour(g, 0, perimeter_radius, waypoints_per_goal, noise=noise)


def charles_square_goals(n: int = 14, seed: int = 2010) -> np.ndarray:
    """``n`` goals in a 180 m × 130 m park-sized rectangle, at least 25 m apart (seeded)."""
    rng = np.random.default_rng(seed)
    pts = []
    while len(pts) < n:
        q = rng.uniform([0, 0], [180, 130])
        if all(np.hypot(*(q - p)) >= 25 for p in pts):
            pts.append(q)
    return np.round(np.array(pts), 1)


def charles_square_analogue(perimeter_radius: float = 12.0, waypoints_per_goal: int = 48, n: int = 14,
                            seed: int = 2010) -> SurveillanceTour:
    """An **analogue** of A7's Charles-Square scenario: ``n`` generated goals (A7 publishes none) with
    A7's outdoor noise."""
    return SurveillanceTour(charles_square_goals(n, seed), 0, perimeter_radius, waypoints_per_goal, noise=A7_NOISE)


def room_landmarks(width: float = 3.75, height: float = 4.375, margin: float = 1.5, spacing: float = 0.5,
                   kind: str = "points") -> LandmarkMap:
    """Landmarks on the walls of a room ``margin`` outside the goal rectangle (invented for A8's
    MMP5 scenario: the thesis shows them only in a figure): points every ``spacing`` metres, or the
    four walls as polygon edges."""
    x0, y0, x1, y1 = -margin, -margin, width + margin, height + margin
    if kind == "polygons":
        return LandmarkMap(polygons=[np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])])
    xs, ys = np.arange(x0, x1 + 1e-9, spacing), np.arange(y0, y1 + 1e-9, spacing)
    pts = np.vstack([np.column_stack([xs, np.full_like(xs, y0)]), np.column_stack([xs, np.full_like(xs, y1)]),
                     np.column_stack([np.full_like(ys, x0), ys]), np.column_stack([np.full_like(ys, x1), ys])])
    return LandmarkMap(points=np.unique(pts, axis=0))


def a8_rectangle(landmarks: str = "global", perimeter_radius=(0.5, 1.0, 1.5, 2.2),
                 waypoints_per_goal: int = 24) -> SurveillanceTour:
    """A8's MMP5 scenario: goals on a 3.750 m × 4.375 m rectangle, several perimeters, the global model
    or a local one (``"points"`` / ``"polygons"`` of :func:`room_landmarks`)."""
    g = np.array([[0, 0], [3.75, 0], [3.75, 4.375], [0, 4.375]])
    lm = None if landmarks == "global" else room_landmarks(kind=landmarks)
    return SurveillanceTour(g, 0, perimeter_radius, waypoints_per_goal, noise=A8_MMP5_NOISE, landmarks=lm)


def park_map() -> PolygonMap:
    """An invented 90 m × 70 m park with four lawns/ponds as obstacles (A8's map is not published)."""
    holes = [[(15, 15), (38, 15), (38, 30), (15, 30)], [(50, 12), (75, 12), (75, 28), (50, 28)],
             [(15, 42), (35, 42), (35, 58), (15, 58)], [(48, 40), (78, 40), (70, 58), (50, 58)]]
    return PolygonMap.rectangle(90, 70, holes=holes, name="park-analogue")


def a8_park_analogue(perimeter_radius=5.0, waypoints_per_goal: int = 16) -> SurveillanceTour:
    """An **analogue** of A8's Charles-Square park scenario: 5 goals in :func:`park_map`, A8's P3AT
    noise, ``d_p = 5 m``."""
    g = np.array([[5.0, 5.0], [44.0, 6.0], [84.0, 35.0], [42.0, 64.0], [6.0, 36.0]])
    return SurveillanceTour(g, 0, perimeter_radius, waypoints_per_goal, noise=A8_P3AT_NOISE, map=park_map())


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Instances of this family for :func:`solvers.compare` and ``navopt demo`` (``quick``: smaller)."""
    k = 12 if quick else 48
    out = [("surveillance-a7-square", a7_square(waypoints_per_goal=k)),
           ("surveillance-a8-rectangle", a8_rectangle(waypoints_per_goal=8 if quick else 24))]
    if not quick:
        out.append(("surveillance-charles-analogue", charles_square_analogue()))
        out.append(("surveillance-park-analogue", a8_park_analogue()))
    return out


#: the four path variants of A7 §V
METHODS = ("simple", "single-perim", "dadapt-ring", "dadapt-perim")


def method_runs(problem, methods=METHODS, runs: int = 50, seed: int = 0, front=None, **options) -> list[dict]:
    """Run every method ``runs`` times (seeds ``seed, seed+1, …``; A7 averages 50 solutions) and
    return one row per run: ``L``, ``E_max``, solve seconds and, given an exact ``front``, the
    ``E_max`` excess over the front at equal or shorter length (:meth:`ParetoFront.excess`)."""
    rows = []
    for m in methods:
        for k in range(runs):
            t0 = time.perf_counter()
            r = solve(problem, m, seed=seed + k, **options)
            sec = time.perf_counter() - t0
            sol = r.solution
            rows.append(dict(method=m, run=k, L=sol.length, E_max=sol.e_max, seconds=sec,
                             excess=np.nan if front is None else front.excess(sol.length, sol.e_max),
                             route=sol))
    return rows


def summarise_runs(rows) -> list[dict]:
    """Per method: mean ``L`` and ``E_max`` (A7's averages), the best run by ``E_max`` (``E_best``)
    with its ``L`` and front excess, mean milliseconds."""
    out = []
    for m in dict.fromkeys(r["method"] for r in rows):
        rs = [r for r in rows if r["method"] == m]
        b = min(rs, key=lambda r: r["E_max"])
        out.append(dict(method=m, runs=len(rs), L_mean=float(np.mean([r["L"] for r in rs])),
                        E_mean=float(np.mean([r["E_max"] for r in rs])), E_best=b["E_max"], L_best=b["L"],
                        excess_mean=float(np.mean([r["excess"] for r in rs])), excess_best=b["excess"],
                        ms_mean=1e3 * float(np.mean([r["seconds"] for r in rs])), best_route=b["route"]))
    return out
