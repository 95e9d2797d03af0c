"""The methods of :class:`RobustLandmarkPlacement`: lazy greedy with the Wolsey bound (§V), the exact MILP-free
search for small instances, and the random and grid baselines of §VI."""

from __future__ import annotations

import heapq
import itertools
import math
import time

import numpy as np

from solvers import Result, Status

from .solution import TOLERANCE, robust_subsets


def greedy(problem, *, time_limit=None, seed=None, threads=None, lazy: bool = True, batch: int = 16) -> Result:
    """Algorithm 1 with lazy evaluations on F(k, ε, A) of eqs. 7-12; bound from Wolsey (eq. 14).

    Lazy evaluation takes a candidate's last gain as an upper bound on its gain now, which holds only if
    F is submodular.  When a re-evaluated gain exceeds its stale bound, the step falls back to evaluating
    every candidate (the plain greedy step), the message says how often, and the bound returned is only
    ``k + 1`` instead of Wolsey's (which assumes submodularity too; :func:`formulations.landmark_placement.submodularity_violations`
    measures how often it fails).  ``raw`` holds both forms of the bound: the scale-free one returned as
    ``bound`` and the paper's eq. (14), ``|A| / (1 + ln max_L F({L}))``, which presumes integer-valued F.
    """
    bad = problem._infeasible()
    if bad is not None:
        return bad
    t0 = time.perf_counter()
    obj = problem.objective_function()
    n = problem.num_candidates
    A: list[int] = []
    FA = obj.value(A)
    gains: list[float] = []
    # heap of (-stale gain, index); gains start at +inf (never evaluated)
    heap = [(-math.inf, j) for j in range(n)]
    heapq.heapify(heap)
    fallbacks = 0
    while not obj.feasible(A):
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            return Result(Status.NO_SOLUTION, termination="time_limit",
                          message=f"time limit after {len(A)} greedy steps ({obj.set_evaluations} objective "
                                  "evaluations)")
        if not heap:
            break
        if lazy:
            fresh: set[int] = set()
            best = None
            while heap:
                if time_limit is not None and time.perf_counter() - t0 > time_limit:
                    return Result(Status.NO_SOLUTION, termination="time_limit",
                                  message=f"time limit in greedy step {len(A) + 1} ({obj.set_evaluations} objective "
                                          "evaluations)")
                if heap[0][1] in fresh:
                    best = heapq.heappop(heap)
                    break
                take = []
                # never-evaluated candidates (bound +inf) are evaluated together in one batch
                # (at most 256 at a time, so a time limit is checked between batches)
                width = min(len(heap), 256) if heap[0][0] == -math.inf else max(1, batch)
                stale = []
                while heap and len(take) < width and heap[0][1] not in fresh:
                    bound_j, j_ = heapq.heappop(heap)
                    take.append(j_)
                    stale.append(-bound_j)
                vals = obj.values_with(A, take)
                grew = any(v - FA > s + TOLERANCE * max(1.0, abs(s)) for v, s in zip(vals, stale) if math.isfinite(s))
                for v, j in zip(vals, take):
                    heapq.heappush(heap, (-(v - FA), j))
                fresh.update(take)
                if grew:  # a gain grew: F is not submodular here, the stale bounds are not bounds
                    fallbacks += 1
                    cand = [j_ for _, j_ in heap]
                    every = obj.values_with(A, cand)
                    heap = [(-(v - FA), j_) for v, j_ in zip(every, cand)]
                    heapq.heapify(heap)
                    best = heapq.heappop(heap)
                    break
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
    lower = problem._wolsey_bound(len(A), gains)
    singletons = obj.values_with([], list(range(n))) - obj.value([])
    top = float(np.max(singletons)) if n else 0.0
    paper = float(math.ceil(len(A) / (1.0 + math.log(top)) - 1e-9)) if top >= 1.0 else None
    proven = float(problem.k + 1) if A else 0.0  # holds without submodularity: k + 1 landmarks at least
    note = (f"; lazy evaluations fell back to a full step {fallbacks} time(s): F is not submodular here, so "
            f"no Wolsey bound is claimed (bound {proven:g} = k + 1)" if fallbacks
            else f"; Wolsey bound (valid if F is submodular) {lower}")
    return Result(Status.FEASIBLE, solution=problem.landmark_set(A), bound=proven if fallbacks else lower,
                  message=f"greedy ({'lazy' if lazy else 'plain'}): {len(A)} landmarks, "
                          f"{obj.set_evaluations} objective evaluations, {obj.trace_evaluations} covariance "
                          f"recursions{note}",
                  raw={"order": A, "gains": gains, "objective_evaluations": obj.set_evaluations,
                       "covariance_recursions": obj.trace_evaluations, "lazy_fallbacks": fallbacks,
                       "wolsey_scale_free": lower, "wolsey_eq14": paper, "max_singleton_gain": top},
                  metrics={"lazy_fallbacks": fallbacks, "objective_evaluations": obj.set_evaluations})


def wolsey_bound(problem, size: int, gains: list[float]) -> float:
    r"""Lower bound on :math:`|\mathcal A^\star|` from Wolsey (1982): :math:`|\mathcal A_{greedy}| \le
    |\mathcal A^\star| (1 + \ln(\theta_1 / \theta_{last}))`, the scale-free form of eq. (14)
    (:math:`\theta_i` the greedy's gains); at least :math:`k + 1` when the empty set violates."""
    base = float(problem.k + 1) if size else 0.0
    if not gains:
        return base
    ratio = 1.0 + math.log(max(gains[0], max(gains)) / max(gains[-1], 1e-300))
    return float(max(base, math.ceil(size / ratio - 1e-9)))


def exact(problem, *, time_limit=None, seed=None, threads=None, chunk: int = 512) -> Result:
    """Search by increasing cardinality with pruning; optimal (ground truth) for small V."""
    bad = problem._infeasible()
    if bad is not None:
        return bad
    t0 = time.perf_counter()
    obj = problem.objective_function()
    n, k = problem.num_candidates, problem.k
    if obj.feasible(()):
        return Result(Status.OPTIMAL, solution=problem.landmark_set(()), bound=0.0, message="the empty set suffices")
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
                    return Result(Status.OPTIMAL, solution=problem.landmark_set(c), bound=float(s),
                                  message=f"exact search: optimum {s}, {obj.trace_evaluations} covariance "
                                          f"recursions")
    return Result(Status.INFEASIBLE, message="no subset of V meets the bound with k missing")


def observed_candidates(problem) -> np.ndarray:
    return np.flatnonzero(problem.observable.any(axis=0))


def baseline_result(problem, chosen, name):
    sol = problem.landmark_set(chosen)
    viol, missing, t = problem.worst_case(sol.chosen)
    if viol > TOLERANCE * 10:
        return Result(Status.NO_SOLUTION, solution=sol,
                      message=f"{name}: the {len(chosen)} landmarks violate the bound (with {list(missing)} "
                              f"missing, tr = {viol + problem.epsilon[t]:.4g} at t = {t})")
    return Result(Status.FEASIBLE, solution=sol, message=f"{name}: {len(chosen)} landmarks meet the bound")


def random(problem, *, time_limit=None, seed=None, threads=None, size: int | None = None) -> Result:
    """Baseline: ``size`` landmarks sampled uniformly from the candidates the robot can observe (§VI-B).
    Status NO_SOLUTION (with the set attached) when they violate the bound."""
    pool = problem._observed_candidates()
    size, stopped = baseline_size(problem, size, time_limit)
    if stopped is not None:
        return stopped
    rng = np.random.default_rng(seed if seed is not None else 0)
    chosen = rng.choice(pool, size=min(size, pool.size), replace=False)
    return problem._baseline_result(chosen, "random")


def grid(problem, *, time_limit=None, seed=None, threads=None, size: int | None = None) -> Result:
    """Baseline: ``size`` landmarks in a regular grid over the observed area, each snapped to the nearest
    unused observable candidate (§VI-B)."""
    pool = problem._observed_candidates()
    size, stopped = baseline_size(problem, size, time_limit)
    if stopped is not None:
        return stopped
    size = min(size, pool.size)
    P = problem.candidates[pool]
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
    return problem._baseline_result(used, "grid")


def baseline_size(problem, size, time_limit=None):
    """``(size, None)``: the baselines' set size, by default the greedy's (run within 80 % of
    ``time_limit``); ``(None, result)`` when that greedy hit the limit (a ``NO_SOLUTION`` result that
    says so: pass ``size=`` to skip the greedy)."""
    if size is None:
        r = problem.solve("greedy", time_limit=None if time_limit is None else 0.8 * time_limit)
        if r.termination == "time_limit" and not r.status.has_solution:
            return None, Result(Status.NO_SOLUTION, termination="time_limit",
                                message=f"time limit ({time_limit:g} s) hit by the greedy that sets the baseline's "
                                        "size; pass size= to skip it")
        if not r.status.has_solution:
            raise ValueError("size is required when the greedy finds no set")
        size = len(r.solution.chosen)
    if not isinstance(size, (int, np.integer)) or size < 1:
        raise ValueError(f"size must be a positive integer, got {size!r}")
    return int(size), None
