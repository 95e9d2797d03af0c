r"""Monte-Carlo replay of a taught route with SURFNav's noise model (the simulated counterpart of
A7's reliability table and A8's goal distances).

Each simulated run draws the position error segment by segment from the model the covariances come
from (A6 Eq. 8): ``e' = N e + u s_ν + v ξ`` with the longitudinal noise ``s_ν ~ N(0, S_11)``
(``S_11 = s^p η²``) along the segment direction ``u`` and the lateral noise ``ξ ~ N(0, τ²)`` along
``v``, ``e = 0`` at the start goal (or carried over from the previous loop with ``loops > 1``, whose
limit is A6's ``C_∞``).  A goal visit **succeeds** when ``|e_g| ≤ success_radius``.

This is a simulation of the *model*, not of a robot: A7's 82.5 % → 95 % (AR.Drone, cards detected
from the bottom camera) and A8's 0.89 → 0.58 m and 16.6 → 12.8 cm (P3AT, MMP5) are real-robot
numbers that cannot be reproduced here; only their trend (fewer misses, smaller distances with
``dadapt``) can be compared.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .covariance import segment_transfer

__all__ = ["ReplayStatistics", "replay"]


@dataclass(frozen=True)
class ReplayStatistics:
    """Per-goal results of the simulated runs.

    Attributes
    ----------
    errors : ndarray, shape (runs, n)
        Distance of the robot from every goal when it announces the goal (last loop).
    success_radius : float
    """
    errors: np.ndarray
    success_radius: float

    @property
    def success_rate(self) -> np.ndarray:
        """Fraction of runs within ``success_radius`` of each goal."""
        return (self.errors <= self.success_radius).mean(axis=0)

    @property
    def overall_success(self) -> float:
        """Fraction of all goal visits that succeed (A7 Table II's "overall")."""
        return float((self.errors <= self.success_radius).mean())

    @property
    def mean_distance(self) -> np.ndarray:
        """Mean distance to each goal (A8 Tables I–II)."""
        return self.errors.mean(axis=0)


def replay(problem, route, runs: int = 1000, success_radius: float = 1.0, loops: int = 1, seed=None) -> ReplayStatistics:
    """Simulate ``runs`` replays of ``route`` (a :class:`~.solution.SurveillanceRoute` of ``problem``).

    Examples
    --------
    >>> from formulations.surveillance import SurveillanceTour
    >>> p = SurveillanceTour([(0, 0), (20, 0), (20, 20), (0, 20)], 0, 5.0, waypoints_per_goal=8)
    >>> r = p.solve("simple", tour_method="mtz")
    >>> st = replay(p, r.solution, runs=20000, seed=0)
    >>> rms = np.sqrt((st.errors ** 2).mean(axis=0))          # sqrt(trace A_g) in expectation
    >>> bool(np.allclose(rms, np.sqrt(np.trace(r.solution.goal_covariances, axis1=1, axis2=2)), rtol=0.03))
    True
    """
    if runs < 1 or loops < 1:
        raise ValueError(f"runs and loops must be >= 1, got runs = {runs}, loops = {loops}")
    if not (success_radius > 0 and np.isfinite(success_radius)):
        raise ValueError(f"success_radius must be a positive finite number, got {success_radius!r}")
    rng = np.random.default_rng(seed)
    poly = np.asarray(route.polyline, dtype=float)
    visits = np.asarray(route.visits, dtype=np.int64)
    N, _, s = segment_transfer(poly[:-1], poly[1:], problem.noise, problem.landmarks)
    d = poly[1:] - poly[:-1]
    u = d / np.where(s > 0, s, 1.0)[:, None]
    v = np.column_stack([-u[:, 1], u[:, 0]])
    sd_long = np.sqrt(problem.noise.longitudinal_variance(s))
    sd_lat = np.where(s > 0, problem.noise.heading, 0.0)
    e = np.zeros((runs, 2))
    at = np.zeros((runs, len(poly), 2))
    for _ in range(loops):
        at[:, 0] = e
        for i in range(len(N)):
            z1, z2 = rng.standard_normal(runs), rng.standard_normal(runs)
            e = e @ N[i].T + (sd_long[i] * z1)[:, None] * u[i] + (sd_lat[i] * z2)[:, None] * v[i]
            at[:, i + 1] = e
    return ReplayStatistics(np.linalg.norm(at[:, visits], axis=2), float(success_radius))
