r"""Robust landmark placement (Beinhofer, Müller, Krause, Burgard): the fewest landmarks that bound the
a-priori deviation covariance along a trajectory even when any k of them are missing.

.. math::

    \mathcal A^\star = \operatorname*{argmin}_{\mathcal A \subseteq \mathcal V} |\mathcal A|
    \quad\text{s.t.}\quad \max_{\mathcal B \subseteq \mathcal A,\ |\mathcal B| \le k}
    tr\big(\hat S_t^{\mathcal A \setminus \mathcal B}\big) \le \epsilon_t \quad \forall t
    \qquad\text{(eqs. 3–4)}

with :math:`\hat S_t` from the linearised LQG cycle of :mod:`formulations.uncertainty` (appendix,
eqs. 15–21) under the conservative observability of eq. (6).  Methods:

``"greedy"``
    Algorithm 1 on the truncated, k-averaged objective :math:`F(k, \epsilon_{1:T}, \mathcal A)` of
    eqs. (7)–(12), with lazy (and batched) evaluations; reports Wolsey's bound (eq. 14).
``"exact"``
    Search by increasing cardinality with pruning (every :math:`|\mathcal A| - k` subset must itself
    meet the bound), batched; ground truth for small :math:`\mathcal V`.
``"random"``, ``"grid"``
    The paper's baselines (§VI-B) with a given number of landmarks in the area the robot observes.

The scenes of the paper (§VI-A sweeping and surveillance, §VI-B random six-goal trajectories in
15 m × 15 m) are not given numerically; :func:`sweeping_scene`, :func:`surveillance_scene` and
:func:`random_trajectory_scene` build them to its description.

References
----------
M. Beinhofer, J. Müller, A. Krause, W. Burgard, "Robust Landmark Selection for Mobile Robot
Navigation", IROS 2013, §III–§VI and appendix.  L. A. Wolsey, "An analysis of the greedy algorithm
for the submodular set covering problem", Combinatorica 2 (1982).  M. Minoux, "Accelerated greedy
algorithms for maximizing submodular set functions" (1978) — lazy evaluations.
"""

from __future__ import annotations

import heapq
import itertools
import math
import time
from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np

from solvers import Model, Result, Status, Verdict, method

from .uncertainty import (DifferentialDrive, HolonomicDrive, LinearizedNavigation, RangeBearingSensor, Trajectory,
                          check_spd, obstacle_union, confidence_ellipse, conservative_observability,
                          random_goal_trajectory, surveillance_trajectory, sweeping_trajectory)

__all__ = ["RobustLandmarkPlacement", "LandmarkSet", "sweeping_scene", "surveillance_scene",
           "random_trajectory_scene", "robust_subsets"]

_TOL = 1e-9


def robust_subsets(chosen: Sequence[int], k: int):
    """Every ``A \\ B`` for ``B ⊆ A`` with ``|B| ≤ k`` (as sorted tuples), ``B = ∅`` first.

    Examples
    --------
    >>> robust_subsets([1, 2, 3], 1)
    [(1, 2, 3), (2, 3), (1, 3), (1, 2)]
    """
    chosen = tuple(sorted(int(j) for j in chosen))
    out = []
    for r in range(0, min(k, len(chosen)) + 1):
        for B in itertools.combinations(chosen, r):
            out.append(tuple(j for j in chosen if j not in B))
    return out


@dataclass(frozen=True, eq=False)
class LandmarkSet:
    """A chosen landmark set with what is needed to draw it.

    Attributes
    ----------
    chosen : tuple of int
        Indices into the model's candidates (sorted).
    positions : numpy.ndarray, shape (len(chosen), 2)
    candidates : numpy.ndarray
        All candidate locations (red dots of Fig. 3).
    trajectory : Trajectory
    covariances : numpy.ndarray, shape (T, 3, 3) or None
        :math:`\\hat S_t` with every chosen landmark observed (for the 99 % ellipses).
    obstacles : tuple
    """

    chosen: tuple[int, ...]
    positions: np.ndarray
    candidates: np.ndarray | None = None
    trajectory: Trajectory | None = None
    covariances: np.ndarray | None = None
    obstacles: tuple = ()

    def __len__(self) -> int:
        return len(self.chosen)

    def plot(self, ax=None, ellipses: int = 25, highlight: Sequence[int] = (), probability: float = 0.99):
        """Trajectory (blue), candidates (red dots), chosen landmarks (red triangles), ``highlight``
        (pink) and the ``probability`` a-priori confidence ellipses at ``ellipses`` evenly spaced steps,
        as in the paper's Fig. 3."""
        import matplotlib.pyplot as plt
        from matplotlib.patches import Polygon as MplPolygon

        ax = ax if ax is not None else plt.gca()
        for ob in self.obstacles:
            xy = np.asarray(ob.exterior.coords) if hasattr(ob, "exterior") else np.asarray(ob)
            ax.add_patch(MplPolygon(xy, closed=True, color="0.75"))
        if self.trajectory is not None:
            self.trajectory.plot(ax)
            if self.covariances is not None and ellipses:
                idx = np.linspace(0, self.trajectory.num_steps - 1, ellipses).astype(int)
                for t in idx:
                    e = confidence_ellipse(self.covariances[t][:2, :2], probability) + self.trajectory.states[t, :2]
                    ax.fill(e[:, 0], e[:, 1], color="tab:blue", alpha=0.25, lw=0)
        if self.candidates is not None:
            ax.plot(self.candidates[:, 0], self.candidates[:, 1], ".", color="tab:red", ms=2)
        if len(self.chosen):
            ax.plot(self.positions[:, 0], self.positions[:, 1], "^", color="tab:red", ms=8)
        hl = [i for i, j in enumerate(self.chosen) if j in set(highlight)]
        if hl:
            ax.plot(self.positions[hl, 0], self.positions[hl, 1], "^", color="hotpink", ms=10)
        ax.set_aspect("equal")
        ax.set_title(f"{len(self.chosen)} landmarks")
        return ax


@dataclass(frozen=True, eq=False)
class RobustLandmarkPlacement(Model):
    r"""Fewest landmarks with :math:`tr(\hat S_t^{\mathcal A \setminus \mathcal B}) \le \epsilon_t` for all
    :math:`t` and every :math:`|\mathcal B| \le k` (eqs. 3–4).

    Parameters
    ----------
    trajectory : Trajectory
        The desired trajectory (with its robot model, :class:`~formulations.uncertainty.DifferentialDrive`
        or :class:`~formulations.uncertainty.HolonomicDrive`, which carries the motion noise :math:`M`).
    candidates : array_like, shape (n, 2)
        Possible landmark locations :math:`\mathcal V`.
    epsilon : float or array_like, shape (T,)
        Bounds :math:`\epsilon_t > 0` on the trace (0.05 in the paper).
    k : int
        Robustness: number of landmarks that may be missing, ``0 <= k < n``.
    sensor : RangeBearingSensor
        Range, noise :math:`N` and field of view (5 m, circular in the paper).
    obstacles : sequence of shapely polygons or coordinate arrays
        Block the line of sight of wall landmarks.
    mounting : {"wall", "ceiling"}
        Wall landmarks are occluded by obstacles and may not lie inside one; ceiling landmarks are
        seen over obstacles (range measured in the floor plane).
    delta : float
        Probability :math:`\delta` of the observability constraint (1 %).
    state_weight, input_weight : array_like, optional
        LQR weights :math:`C`, :math:`D` of eq. (1) (identity by default).
    initial_covariance : array_like, optional
        :math:`\hat P_1` (default diag(0.01, 0.01, 0.001)).

    Examples
    --------
    >>> from formulations.uncertainty import Trajectory, DifferentialDrive
    >>> tr = Trajectory.from_waypoints([(0, 0), (8, 0)], DifferentialDrive(), speed=0.5)
    >>> V = np.array([[x, 1.0] for x in range(0, 9, 2)])
    >>> p = RobustLandmarkPlacement(tr, V, epsilon=0.05, k=0)
    >>> r = p.solve("greedy")
    >>> r.status.name, r.objective == len(r.solution.chosen)
    ('FEASIBLE', True)
    >>> p.solve("exact").objective <= r.objective
    True

    References
    ----------
    Beinhofer et al. 2013, §III (eqs. 3–4), §IV (eqs. 6–12, Algorithm 1), §V (eq. 14), appendix.
    """

    trajectory: Trajectory
    candidates: np.ndarray
    epsilon: Any = 0.05
    k: int = 0
    sensor: RangeBearingSensor = field(default_factory=RangeBearingSensor)
    obstacles: tuple = ()
    mounting: str = "ceiling"
    delta: float = 0.01
    state_weight: Any = None
    input_weight: Any = None
    initial_covariance: Any = None
    name: str = ""
    _system: Any = field(default=None, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.trajectory, Trajectory):
            raise TypeError(f"trajectory must be a Trajectory, got {type(self.trajectory).__name__}")
        T = self.trajectory.num_steps
        V = np.asarray(self.candidates, dtype=float)
        if V.ndim != 2 or V.shape[1] != 2 or V.shape[0] == 0:
            raise ValueError(f"candidates must have shape (n >= 1, 2), got {V.shape}")
        if not np.isfinite(V).all():
            raise ValueError("candidates has a non-finite coordinate")
        V.setflags(write=False)
        object.__setattr__(self, "candidates", V)
        eps = np.asarray(self.epsilon, dtype=float)
        eps = np.full(T, float(eps)) if eps.ndim == 0 else eps
        if eps.shape != (T,):
            raise ValueError(f"epsilon must be a scalar or have shape ({T},), got {eps.shape}")
        if not np.isfinite(eps).all() or (eps <= 0).any():
            t = int(np.flatnonzero(~(eps > 0) | ~np.isfinite(eps))[0])
            raise ValueError(f"epsilon[{t}] = {eps[t]} must be a positive finite bound on the trace")
        eps.setflags(write=False)
        object.__setattr__(self, "epsilon", eps)
        if isinstance(self.k, bool) or not isinstance(self.k, (int, np.integer)):
            raise TypeError(f"k must be an integer, got {self.k!r}")
        if not 0 <= self.k < V.shape[0]:
            raise ValueError(f"k = {self.k} must satisfy 0 <= k < |V| = {V.shape[0]}")
        object.__setattr__(self, "k", int(self.k))
        if self.mounting not in ("wall", "ceiling"):
            raise ValueError(f"mounting must be 'wall' or 'ceiling', got {self.mounting!r}")
        if not 0 < self.delta < 1:
            raise ValueError(f"delta must be in (0, 1), got {self.delta!r}")
        if not isinstance(self.sensor, RangeBearingSensor):
            raise TypeError(f"sensor must be a RangeBearingSensor, got {type(self.sensor).__name__}")
        for nm in ("state_weight", "input_weight", "initial_covariance"):
            v = getattr(self, nm)
            if v is not None:
                object.__setattr__(self, nm, check_spd(nm, v))
        obstacles = tuple(self.obstacles or ())
        union, _ = obstacle_union(obstacles, erosion=0.0)
        object.__setattr__(self, "obstacles", tuple(getattr(union, "geoms", [union])) if union is not None else ())
        if union is not None and self.mounting == "wall":
            import shapely

            inner = union.buffer(-1e-3)
            inside = shapely.contains_xy(inner, V[:, 0], V[:, 1])
            if inside.any():
                j = int(np.flatnonzero(inside)[0])
                raise ValueError(f"candidates[{j}] = {V[j].tolist()} lies inside an obstacle")
        obs = conservative_observability(self.trajectory, V, self.sensor, eps, self.delta, obstacles,
                                         occlusion=(self.mounting == "wall"))
        system = LinearizedNavigation(self.trajectory, V, self.sensor, obs, self.state_weight, self.input_weight,
                                      self.initial_covariance)
        object.__setattr__(self, "_system", system)

    # --------------------------------------------------------------------------- evaluation
    @property
    def system(self) -> LinearizedNavigation:
        """The linearised navigation cycle (shared, precomputed)."""
        return self._system

    @property
    def num_candidates(self) -> int:
        return int(self.candidates.shape[0])

    @property
    def observable(self) -> np.ndarray:
        r""":math:`\widehat{obs}(t, L)`, shape (T, n)."""
        return self._system.observable

    def traces(self, subsets) -> np.ndarray:
        """``tr(Ŝ_t)`` for each subset, shape (T, len(subsets))."""
        return self._system.traces(subsets)

    def worst_case(self, chosen) -> tuple[float, tuple[int, ...], int]:
        """``(max over B, t of tr(Ŝ_t^{A∖B}) - ε_t, worst missing set B, worst t)``."""
        chosen = tuple(sorted(int(j) for j in chosen))
        subs = robust_subsets(chosen, self.k)
        tr = self.traces(subs) - self.epsilon[:, None]
        t, b = np.unravel_index(int(np.argmax(tr)), tr.shape)
        missing = tuple(j for j in chosen if j not in subs[b])
        return float(tr[t, b]), missing, int(t)

    def max_trace(self, chosen, missing=()) -> float:
        """:math:`\\max_t tr(\\hat S_t^{\\mathcal A \\setminus \\mathcal B})` for one missing set."""
        keep = [j for j in chosen if j not in set(missing)]
        return float(self.traces([keep]).max())

    def landmark_set(self, chosen) -> LandmarkSet:
        """The solution object for ``chosen`` (with :math:`\\hat S_t` for the ellipses)."""
        chosen = tuple(sorted(int(j) for j in chosen))
        _, covs = self._system.traces([chosen], return_covariances=True)
        return LandmarkSet(chosen, self.candidates[list(chosen)].reshape(-1, 2), self.candidates, self.trajectory,
                           covs[:, 0], self.obstacles)

    def forms(self):
        return ()

    def compile(self, form):
        raise TypeError("RobustLandmarkPlacement has no intermediate form; use its methods "
                        "('greedy', 'exact', 'random', 'grid')")

    def verify(self, solution) -> Verdict:
        """Recompute the worst trace over every subset of at most ``k`` missing landmarks (eq. 4);
        objective = number of landmarks (eq. 3)."""
        chosen = tuple(getattr(solution, "chosen", solution))
        n = self.num_candidates
        if any(not (0 <= int(j) < n) for j in chosen):
            return Verdict(False, None, (f"chosen names a candidate outside 0..{n - 1}",))
        if len(set(chosen)) != len(chosen):
            return Verdict(False, float(len(set(chosen))), ("a candidate is chosen twice",))
        viol, missing, t = self.worst_case(chosen)
        if viol > _TOL * 10:
            return Verdict(False, float(len(chosen)), (
                f"with landmarks {list(missing)} missing, tr(S_{t}) = {viol + self.epsilon[t]:.6g} exceeds "
                f"epsilon_{t} = {self.epsilon[t]:.6g}",))
        return Verdict(True, float(len(chosen)))

    def infeasibility_certificate(self):
        """When even all of :math:`\\mathcal V` (none missing) violates the bound: the worst time step,
        its trace and bound (valid under the monotonicity of the trace in the landmark set)."""
        tr = self.traces([range(self.num_candidates)])[:, 0]
        gap = tr - self.epsilon
        t = int(np.argmax(gap))
        if gap[t] <= _TOL:
            return None
        return {"time_step": t, "trace": float(tr[t]), "epsilon": float(self.epsilon[t])}

    def verify_certificate(self, certificate) -> Verdict:
        """Recompute the trace of the full candidate set at the certificate's time step."""
        t = int(certificate["time_step"])
        tr = float(self.traces([range(self.num_candidates)])[t, 0])
        ok = tr > self.epsilon[t] + _TOL
        return Verdict(ok, None, () if ok else (f"tr(S_{t}) = {tr:.6g} with all candidates meets the bound",))

    def _infeasible(self):
        cert = self.infeasibility_certificate()
        if cert is None:
            return None
        return Result(Status.INFEASIBLE, certificate=cert,
                      message=f"no subset of V meets the bound: with all {self.num_candidates} candidates "
                              f"tr(S_t) = {cert['trace']:.4g} > epsilon = {cert['epsilon']:.4g} at worst time "
                              f"step t = {cert['time_step']}")

    # --------------------------------------------------------------------------- objective of eqs. 7-12
    def objective_function(self):
        """A fresh :class:`_Objective` (cache + evaluation counters) for ``F(k, ε, ·)``."""
        return _Objective(self)

    # --------------------------------------------------------------------------- methods
    @method("greedy", kind="heuristic")
    def _greedy(self, *, time_limit=None, seed=None, threads=None, lazy: bool = True, batch: int = 16,
                **options) -> Result:
        """Algorithm 1 with lazy evaluations on F(k, ε, A) of eqs. 7-12; bound from Wolsey (eq. 14)."""
        bad = self._infeasible()
        if bad is not None:
            return bad
        t0 = time.perf_counter()
        obj = self.objective_function()
        n = self.num_candidates
        A: list[int] = []
        FA = obj.value(A)
        gains: list[float] = []
        # heap of (-stale gain, index); gains start at +inf (never evaluated)
        heap = [(-math.inf, j) for j in range(n)]
        heapq.heapify(heap)
        while not obj.feasible(A):
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                return Result(Status.NO_SOLUTION, message=f"time limit after {len(A)} greedy steps "
                              f"({obj.set_evaluations} objective evaluations)")
            if not heap:
                break
            if lazy:
                fresh: set[int] = set()
                best = None
                while heap:
                    if heap[0][1] in fresh:
                        best = heapq.heappop(heap)
                        break
                    take = []
                    # never-evaluated candidates (bound +inf) are evaluated together in one batch
                    width = len(heap) if heap[0][0] == -math.inf else max(1, batch)
                    while heap and len(take) < width and heap[0][1] not in fresh:
                        take.append(heapq.heappop(heap)[1])
                    vals = obj.values_with(A, take)
                    for v, j in zip(vals, take):
                        heapq.heappush(heap, (-(v - FA), j))
                    fresh.update(take)
                if best is None:
                    break
                gain, j = -best[0], best[1]
            else:
                cand = [j for _, j in heap]
                vals = obj.values_with(A, cand)
                i = int(np.argmax(vals))
                gain, j = float(vals[i] - FA), cand[i]
                heap = [(0.0, c) for c in cand if c != j]
            if gain <= 1e-15:
                return Result(Status.INFEASIBLE, message=f"greedy stalled after {len(A)} landmarks: no "
                              f"candidate increases F; worst violation {obj.worst(A)[0]:.4g} at t = {obj.worst(A)[2]}")
            A.append(int(j))
            FA = FA + gain
            gains.append(gain)
        if not obj.feasible(A):
            return Result(Status.INFEASIBLE, message="greedy used every candidate without meeting the bound")
        lower = self._wolsey_bound(len(A), gains)
        return Result(Status.FEASIBLE, solution=self.landmark_set(A), bound=lower,
                      message=f"greedy ({'lazy' if lazy else 'plain'}): {len(A)} landmarks, "
                              f"{obj.set_evaluations} objective evaluations, {obj.trace_evaluations} covariance "
                              f"recursions; Wolsey bound (valid if F is submodular) {lower}",
                      raw={"order": A, "gains": gains, "objective_evaluations": obj.set_evaluations,
                           "covariance_recursions": obj.trace_evaluations})

    def _wolsey_bound(self, size: int, gains: list[float]) -> float:
        r"""Lower bound on :math:`|\mathcal A^\star|` from Wolsey (1982): :math:`|\mathcal A_{greedy}| \le
        |\mathcal A^\star| (1 + \ln(\theta_1 / \theta_{last}))`, the scale-free form of eq. (14)
        (:math:`\theta_i` the greedy's gains); at least :math:`k + 1` when the empty set violates."""
        base = float(self.k + 1) if size else 0.0
        if not gains:
            return base
        ratio = 1.0 + math.log(max(gains[0], max(gains)) / max(gains[-1], 1e-300))
        return float(max(base, math.ceil(size / ratio - 1e-9)))

    @method("exact", kind="exact", applies=lambda m: m.num_candidates <= 40)
    def _exact(self, *, time_limit=None, seed=None, threads=None, chunk: int = 512, **options) -> Result:
        """Search by increasing cardinality with pruning; optimal (ground truth) for small V."""
        bad = self._infeasible()
        if bad is not None:
            return bad
        t0 = time.perf_counter()
        obj = self.objective_function()
        n, k = self.num_candidates, self.k
        if obj.feasible(()):
            return Result(Status.OPTIMAL, solution=self.landmark_set(()), bound=0.0, message="the empty set suffices")
        for s in range(k + 1, n + 1):
            combos = itertools.combinations(range(n), s)
            while True:
                block = list(itertools.islice(combos, chunk))
                if not block:
                    break
                if time_limit is not None and time.perf_counter() - t0 > time_limit:
                    return Result(Status.NO_SOLUTION, bound=float(s),
                                  message=f"time limit; every set smaller than {s} is infeasible")
                alive = [c for c in block if not obj.known_violating_subset(c)]
                need = {sub for c in alive for sub in robust_subsets(c, k)}
                obj.evaluate(need)
                for c in alive:
                    if obj.feasible(c):
                        return Result(Status.OPTIMAL, solution=self.landmark_set(c), bound=float(s),
                                      message=f"exact search: optimum {s}, {obj.trace_evaluations} covariance "
                                              f"recursions")
        return Result(Status.INFEASIBLE, message="no subset of V meets the bound with k missing")

    def _observed_candidates(self) -> np.ndarray:
        return np.flatnonzero(self.observable.any(axis=0))

    def _baseline_result(self, chosen, name):
        sol = self.landmark_set(chosen)
        viol, missing, t = self.worst_case(sol.chosen)
        if viol > _TOL * 10:
            return Result(Status.NO_SOLUTION, solution=sol,
                          message=f"{name}: the {len(chosen)} landmarks violate the bound (with {list(missing)} "
                                  f"missing, tr = {viol + self.epsilon[t]:.4g} at t = {t})")
        return Result(Status.FEASIBLE, solution=sol, message=f"{name}: {len(chosen)} landmarks meet the bound")

    @method("random", kind="heuristic")
    def _random(self, *, time_limit=None, seed=None, threads=None, size: int | None = None, **options) -> Result:
        """Baseline: ``size`` landmarks sampled uniformly from the candidates the robot can observe (§VI-B).
        Status NO_SOLUTION (with the set attached) when they violate the bound."""
        pool = self._observed_candidates()
        size = self._baseline_size(size)
        rng = np.random.default_rng(seed if seed is not None else 0)
        chosen = rng.choice(pool, size=min(size, pool.size), replace=False)
        return self._baseline_result(chosen, "random")

    @method("grid", kind="heuristic")
    def _grid(self, *, time_limit=None, seed=None, threads=None, size: int | None = None, **options) -> Result:
        """Baseline: ``size`` landmarks in a regular grid over the observed area, each snapped to the nearest
        unused observable candidate (§VI-B)."""
        pool = self._observed_candidates()
        size = min(self._baseline_size(size), pool.size)
        P = self.candidates[pool]
        lo, hi = P.min(axis=0), P.max(axis=0)
        w, h = np.maximum(hi - lo, 1e-9)
        cols = max(1, int(round(math.sqrt(size * w / h))))
        rows = max(1, math.ceil(size / cols))
        gx = lo[0] + (np.arange(cols) + 0.5) * w / cols
        gy = lo[1] + (np.arange(rows) + 0.5) * h / rows
        pts = np.array([(x, y) for y in gy for x in gx])[:size]
        used: list[int] = []
        for p in pts:
            d = np.hypot(*(P - p).T)
            d[[pool.tolist().index(u) for u in used]] = np.inf
            used.append(int(pool[int(np.argmin(d))]))
        return self._baseline_result(used, "grid")

    def _baseline_size(self, size):
        if size is None:
            r = self.solve("greedy")
            if not r.status.has_solution:
                raise ValueError("size is required when the greedy finds no set")
            size = len(r.solution.chosen)
        if not isinstance(size, (int, np.integer)) or size < 1:
            raise ValueError(f"size must be a positive integer, got {size!r}")
        return int(size)

    # --------------------------------------------------------------------------- Monte-Carlo check
    def monte_carlo_check(self, chosen, *, runs: int = 1000, missing: str | int = "all", controller=None,
                          seed: int | None = 0) -> list[dict]:
        """Simulate the non-linear robot (EKF, :func:`formulations.uncertainty.monte_carlo`) with every
        subset of exactly ``min(k, |A|)`` landmarks hidden (paper §VI-A), or with only the ``missing``
        worst ones by linearised trace when ``missing`` is an integer.

        Returns one row per hidden subset: ``hidden``, ``linearised_max_trace``, ``mc_max_trace``,
        ``deviation_q99`` (99 % quantile of the per-run maximum translational deviation, m), and whether the
        simulated traces stayed below ``epsilon`` at every step.
        """
        from .uncertainty import monte_carlo

        chosen = tuple(sorted(int(j) for j in chosen))
        kk = min(self.k, len(chosen))
        hidden_sets = list(itertools.combinations(chosen, kk))
        keeps = [tuple(j for j in chosen if j not in h) for h in hidden_sets]
        lin = self.traces(keeps)
        worst = lin.max(axis=0)
        order = np.argsort(-worst, kind="stable")
        if missing != "all":
            order = order[:int(missing)]
        rows = []
        for b in order:
            mc = monte_carlo(self.system, chosen, runs=runs, hidden=hidden_sets[b], obstacles=self.obstacles,
                             controller=controller, seed=seed, occlusion=(self.mounting == "wall"))
            rows.append({"hidden": hidden_sets[b], "linearised_max_trace": float(worst[b]),
                         "mc_max_trace": mc.max_trace, "deviation_q99": mc.deviation_quantile(0.99),
                         "below_epsilon": bool((mc.traces <= self.epsilon).all())})
        return rows

    # --------------------------------------------------------------------------- serialisation
    def to_dict(self) -> dict:
        tr = self.trajectory
        return {
            "states": tr.states.tolist(), "controls": tr.controls.tolist(),
            "drive": {"type": type(tr.drive).__name__, "dt": tr.drive.dt,
                      "motion_noise": tr.drive.motion_noise.tolist(), "max_speed": tr.drive.max_speed,
                      "max_turn_rate": tr.drive.max_turn_rate},
            "candidates": self.candidates.tolist(), "epsilon": self.epsilon.tolist(), "k": self.k,
            "sensor": {"sensor_range": self.sensor.sensor_range, "range_noise": self.sensor.range_noise,
                       "bearing_noise": self.sensor.bearing_noise, "field_of_view": self.sensor.field_of_view},
            "obstacles": [np.asarray(o.exterior.coords).tolist() for o in self.obstacles],
            "mounting": self.mounting, "delta": self.delta,
            "state_weight": None if self.state_weight is None else np.asarray(self.state_weight).tolist(),
            "input_weight": None if self.input_weight is None else np.asarray(self.input_weight).tolist(),
            "initial_covariance": None if self.initial_covariance is None else np.asarray(self.initial_covariance).tolist(),
            "name": self.name,
        }

    @classmethod
    def from_dict(cls, d: dict) -> "RobustLandmarkPlacement":
        dd = dict(d["drive"])
        kind = {"DifferentialDrive": DifferentialDrive, "HolonomicDrive": HolonomicDrive}[dd.pop("type")]
        tr = Trajectory(np.array(d["states"]), np.array(d["controls"]), kind(**dd))
        return cls(tr, np.array(d["candidates"]), np.array(d["epsilon"]), d["k"], RangeBearingSensor(**d["sensor"]),
                   tuple(np.array(o) for o in d["obstacles"]), d["mounting"], d["delta"], d["state_weight"],
                   d["input_weight"], d["initial_covariance"], d.get("name", ""))


class _Objective:
    r"""The truncated, k-averaged objective of eqs. (7)–(12) with a cache of covariance recursions.

    :math:`g(\mathcal S) = \frac1T\sum_t \min(tr\,\hat S^\varnothing_t - tr\,\hat S^{\mathcal S}_t,\ tr\,\hat S^\varnothing_t - \epsilon_t)`
    (eqs. 7, 8, 10) and :math:`F(k, \epsilon, \mathcal A)` = mean of :math:`g(\mathcal A \setminus \mathcal B)`
    over :math:`|\mathcal B| \le k` (eq. 9).  Counts objective (set) evaluations and covariance recursions.
    """

    def __init__(self, model: RobustLandmarkPlacement):
        self.model = model
        self.eps = model.epsilon
        self.cache: dict[tuple, tuple[float, float, int]] = {}
        self.set_evaluations = 0
        self.trace_evaluations = 0
        empty = model.traces([()])[:, 0]
        self.trace_evaluations += 1
        self.empty_trace = empty
        self.cap = empty - self.eps
        self.c = float(self.cap.mean())  # eq. 11

    def evaluate(self, subsets) -> None:
        todo = [s for s in {tuple(sorted(s)) for s in subsets} if s not in self.cache]
        step = 2048
        for i in range(0, len(todo), step):
            part = todo[i:i + step]
            tr = self.model.traces(part)
            self.trace_evaluations += len(part)
            g = np.minimum(self.empty_trace[:, None] - tr, self.cap[:, None]).mean(axis=0)
            gap = tr - self.eps[:, None]
            worst_t = np.argmax(gap, axis=0)
            for b, s in enumerate(part):
                self.cache[s] = (float(g[b]), float(gap[worst_t[b], b]), int(worst_t[b]))

    def value(self, A) -> float:
        subs = robust_subsets(A, self.model.k)
        self.evaluate(subs)
        self.set_evaluations += 1
        return float(np.mean([self.cache[s][0] for s in subs]))

    def values_with(self, A, candidates) -> np.ndarray:
        """:math:`F(k, \\epsilon, \\mathcal A \\cup \\{L\\})` for each candidate ``L`` (batched)."""
        subs = {L: robust_subsets(list(A) + [L], self.model.k) for L in candidates}
        self.evaluate([s for v in subs.values() for s in v])
        self.set_evaluations += len(candidates)
        return np.array([np.mean([self.cache[s][0] for s in subs[L]]) for L in candidates])

    def feasible(self, A) -> bool:
        subs = robust_subsets(A, self.model.k)
        self.evaluate(subs)
        return all(self.cache[s][1] <= _TOL for s in subs)

    def worst(self, A):
        subs = robust_subsets(A, self.model.k)
        self.evaluate(subs)
        b = max(subs, key=lambda s: self.cache[s][1])
        return self.cache[b][1], b, self.cache[b][2]

    def known_violating_subset(self, A) -> bool:
        """True when some cached :math:`\\mathcal A \\setminus \\mathcal B` (``|B| <= k``) is known to violate."""
        for s in robust_subsets(A, self.model.k):
            hit = self.cache.get(s)
            if hit is not None and hit[1] > _TOL:
                return True
        return False


# ------------------------------------------------------------------------------------- scenes
def _ceiling_grid(x0, x1, y0, y1, spacing):
    xs = np.arange(x0, x1 + 1e-9, spacing)
    ys = np.arange(y0, y1 + 1e-9, spacing)
    return np.array([(x, y) for y in ys for x in xs])


def sweeping_scene(k: int = 0, epsilon: float = 0.05, spacing: float = 1.0, **kw) -> RobustLandmarkPlacement:
    """The sweeping task of Fig. 3 (left), built to the paper's description: a boustrophedon in an
    obstacle-free 12 m × 10 m area (lanes 2 m apart), landmarks on the ceiling on a ``spacing`` grid.

    Examples
    --------
    >>> sweeping_scene().num_candidates
    143
    """
    tr = sweeping_trajectory()
    V = _ceiling_grid(0, 12, 0, 10, spacing)
    return RobustLandmarkPlacement(tr, V, epsilon, k, mounting="ceiling", name=f"sweeping k={k}", **kw)


def surveillance_obstacles():
    """The two box obstacles of the surveillance scene (14 m × 10 m room)."""
    from shapely.geometry import box

    return (box(2.5, 2.5, 6.0, 7.5), box(8.0, 2.5, 11.5, 7.5))


def surveillance_scene(k: int = 0, epsilon: float = 0.05, spacing: float = 1.0, **kw) -> RobustLandmarkPlacement:
    """The surveillance task of Fig. 3 (right), built to the paper's description: a patrol loop
    around two obstacles in a 14 m × 10 m room, landmarks on the walls (room walls and obstacle
    sides, every ``spacing`` m), line of sight blocked by the obstacles.

    Examples
    --------
    >>> surveillance_scene().mounting
    'wall'
    """
    obstacles = surveillance_obstacles()
    pts = []
    for ob in obstacles + (__import__("shapely.geometry", fromlist=["box"]).box(0, 0, 14, 10),):
        ring = ob.exterior
        n = max(1, int(round(ring.length / spacing)))
        pts += [ring.interpolate(i * ring.length / n).coords[0] for i in range(n)]
    V = np.unique(np.round(np.array(pts), 9), axis=0)
    return RobustLandmarkPlacement(surveillance_trajectory(), V, epsilon, k, obstacles=obstacles, mounting="wall",
                                   name=f"surveillance k={k}", **kw)


def random_trajectory_scene(seed: int, k: int = 0, epsilon: float = 0.05, spacing: float = 1.0,
                            **kw) -> RobustLandmarkPlacement:
    """§VI-B: a trajectory through six random goals in 15 m × 15 m (seeded), ceiling landmarks on a
    ``spacing`` grid.

    Examples
    --------
    >>> random_trajectory_scene(0).num_candidates
    256
    """
    tr = random_goal_trajectory(seed)
    V = _ceiling_grid(0, 15, 0, 15, spacing)
    return RobustLandmarkPlacement(tr, V, epsilon, k, mounting="ceiling", name=f"random seed={seed} k={k}", **kw)
