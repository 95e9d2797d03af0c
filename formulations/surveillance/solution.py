"""Solution types of the surveillance family: a route with its goal covariances, and a Pareto front."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..common.polylines import polyline_length

__all__ = ["SurveillanceRoute", "ParetoFront"]


def _ellipse(ax, center, A, scale, **kw):
    """The 1-σ ellipse of covariance ``A`` about ``center``, axes multiplied by ``scale``."""
    w, V = np.linalg.eigh(0.5 * (A + A.T))
    t = np.linspace(0, 2 * np.pi, 64)
    pts = (V @ (np.sqrt(np.maximum(w, 0))[:, None] * np.vstack([np.cos(t), np.sin(t)]))).T * scale + center
    ax.plot(pts[:, 0], pts[:, 1], **kw)


@dataclass
class SurveillanceRoute:
    """A closed route from the start goal that visits every goal.

    Attributes
    ----------
    polyline : ndarray, shape (k, 2)
        The taught path (first point = last point = the start goal).
    visits : ndarray of int, shape (n,)
        ``polyline[visits[g]]`` is goal ``g`` (the start goal's visit is the route's last point).
    waypoints : ndarray, shape (n, 2), optional
        The auxiliary waypoint before each goal (NaN rows: none), for drawing.
    goal_covariances, goal_errors, length, e_max :
        Filled in by :meth:`SurveillanceTour.verify` (covariances ``A_g``, ``sqrt(λ_max(A_g))``,
        the length ``L`` and ``E_max``).
    """
    polyline: np.ndarray
    visits: np.ndarray
    waypoints: np.ndarray | None = None
    goals: np.ndarray | None = field(default=None, repr=False)
    map: object = field(default=None, repr=False)
    perimeter_radius: tuple = ()
    label: str = ""
    nodes: np.ndarray | None = field(default=None, repr=False)
    goal_covariances: np.ndarray | None = field(default=None, repr=False)
    goal_errors: np.ndarray | None = field(default=None, repr=False)
    length: float | None = None
    e_max: float | None = None

    @property
    def route_length(self) -> float:
        """Euclidean length of the polyline (equals ``length`` once verified)."""
        return polyline_length(np.asarray(self.polyline))

    def plot(self, ax=None, *, scale: float = 4.0, perimeters: bool = True, color="C3"):
        """Draw the map (if any), goals, perimeters, the route, the waypoints and the goal
        covariance ellipses (1 σ, axes × ``scale``: the thesis draws them 4× enlarged); returns the axes."""
        import matplotlib.pyplot as plt

        if self.map is not None:
            ax = self.map.plot(ax)
        elif ax is None:
            _, ax = plt.subplots(figsize=(5.5, 5))
        ax.set_aspect("equal")
        p = np.asarray(self.polyline)
        ax.plot(p[:, 0], p[:, 1], "-", color=color, lw=1.4, label="route", zorder=3)
        if self.goals is not None:
            g = np.asarray(self.goals)
            ax.plot(g[:, 0], g[:, 1], "o", color="C2", ms=7, label="goals", zorder=4)
            if perimeters:
                t = np.linspace(0, 2 * np.pi, 97)
                for r in self.perimeter_radius:
                    for c in g:
                        ax.plot(c[0] + r * np.cos(t), c[1] + r * np.sin(t), ":", color="C2", lw=0.7)
            if self.goal_covariances is not None:
                for k, (c, A) in enumerate(zip(g, self.goal_covariances)):
                    _ellipse(ax, c, A, scale, color="goldenrod", lw=1.2,
                             label=f"1σ ellipse ×{scale:g}" if k == 0 else None)
        if self.nodes is not None:
            ax.plot(self.nodes[:, 0], self.nodes[:, 1], ".", color="C1", ms=3, label="ring nodes", zorder=4)
        if self.waypoints is not None:
            w = np.asarray(self.waypoints, dtype=float)
            w = w[np.isfinite(w).all(axis=1)]
            if len(w):
                ax.plot(w[:, 0], w[:, 1], "s", color="C0", ms=4, label="waypoints", zorder=4)
        ax.set_xlabel("x [m]")
        ax.set_ylabel("y [m]")
        e = "" if self.e_max is None else f", E_max = {self.e_max:.3g} m"
        ax.set_title(f"{self.label or 'route'}: L = {self.route_length:.1f} m{e}")
        ax.legend(loc="best", fontsize=7)
        return ax


@dataclass
class ParetoFront:
    """The non-dominated (length, E_max) pairs over waypoint choices, with their routes' data.

    Attributes
    ----------
    lengths, errors : ndarray, shape (k,)
        Sorted by increasing length (so strictly decreasing error).
    orders : list of tuple
        The goal order of each point.
    choices : list of tuple
        The waypoint index chosen for each goal (``-1``: straight to the goal) in visit order.
    labels_kept : int
        Labels that survived dominance pruning, summed over stages (search effort).
    complete : bool
        False when a time limit stopped the search over orders (then it is not exact).
    """
    lengths: np.ndarray
    errors: np.ndarray
    orders: list
    choices: list
    labels_kept: int = 0
    complete: bool = True

    def __len__(self) -> int:
        return len(self.lengths)

    def best_error_within(self, budget: float) -> float:
        """The least ``E_max`` of a front point with ``L <= budget`` (inf if none)."""
        ok = self.lengths <= budget * (1 + 1e-12)
        return float(self.errors[ok].min()) if ok.any() else np.inf

    def excess(self, length: float, error: float) -> float:
        """Distance of a point to the front: ``error`` minus the front's least ``E_max`` at equal or
        shorter length (negative: the point is better than the front, possible for routes outside
        the front's route class; NaN when the point is shorter than every front route)."""
        best = self.best_error_within(length)
        return float(error - best) if np.isfinite(best) else np.nan

    def plot(self, ax=None, points: dict | None = None):
        """Draw the front as a staircase and, optionally, ``points = {label: [(L, E), ...]}``."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(6, 4))
        ax.step(self.lengths, self.errors, where="post", color="k", lw=1.2, label="exact front")
        ax.plot(self.lengths, self.errors, "k.", ms=4)
        for k, (name, pts) in enumerate((points or {}).items()):
            pts = np.asarray(pts, dtype=float).reshape(-1, 2)
            ax.plot(pts[:, 0], pts[:, 1], "oxs^vD"[k % 6], ms=5, label=name, alpha=0.8)
        ax.set_xlabel("route length L [m]")
        ax.set_ylabel("E_max [m]")
        ax.set_title(f"Pareto front (length, E_max): {len(self)} points")
        ax.legend(fontsize=7)
        return ax
