"""The heuristics of :class:`SetCoverPlacement`: Chvátal's greedy, redundancy removal, local search, LP rounding."""

from __future__ import annotations

import time

import numpy as np

from solvers import LinearProgram, Result, Status, solve

from .solution import harmonic_number


def greedy_cover(problem, costs: np.ndarray | None = None) -> np.ndarray:
    r"""Chvátal's cost-effectiveness greedy for multicover: repeatedly choose the candidate of least
    :math:`c_j / |\{i \in S_j : \text{residual}_i > 0\}|`, ties to the lowest index.

    Returns the chosen indices in the order chosen (vectorised: one sparse update per choice).
    """
    c = problem.costs if costs is None else costs
    A = problem.coverage
    At = A.T.tocsr()
    residual = problem.requirement.astype(np.int64).copy()
    gain = np.asarray(A.sum(axis=0)).ravel()  # uncovered demand each column still serves
    chosen = []
    available = np.ones(problem.num_candidates, dtype=bool)
    while (residual > 0).any():
        score = np.full(problem.num_candidates, np.inf)
        ok = available & (gain > 0)
        if not ok.any():
            break
        score[ok] = c[ok] / gain[ok]
        j = int(np.argmin(score))
        chosen.append(j)
        available[j] = False
        rows = At.indices[At.indptr[j]:At.indptr[j + 1]]
        rows = rows[residual[rows] > 0]
        residual[rows] -= 1
        done = rows[residual[rows] == 0]
        if done.size:
            gain -= np.asarray(A[done].sum(axis=0)).ravel().astype(np.int64)
        gain[j] = 0
    return np.asarray(chosen, dtype=np.int64)


def remove_redundant(problem, chosen) -> np.ndarray:
    """Drop chosen candidates, most expensive first, while every requirement stays met."""
    chosen = np.asarray(sorted(set(int(j) for j in chosen), key=lambda j: (-problem.costs[j], j)),
                        dtype=np.int64)
    cnt = problem.cover_counts(chosen)
    keep = np.ones(chosen.size, dtype=bool)
    At = problem.coverage.T.tocsr()
    for pos, j in enumerate(chosen):
        rows = At.indices[At.indptr[j]:At.indptr[j + 1]]
        if np.all(cnt[rows] - 1 >= problem.requirement[rows]):
            keep[pos] = False
            cnt[rows] -= 1
    return chosen[keep]


def greedy(problem, *, time_limit=None, seed=None, threads=None) -> Result:
    """Chvátal's cost-effectiveness greedy; bound = cost / H(max set size)."""
    bad = problem._infeasible_result()
    if bad is not None:
        return bad
    chosen = problem.greedy_cover()
    cost = float(problem.costs[chosen].sum())
    d = int(np.diff(problem.coverage.T.tocsr().indptr).max())
    H = harmonic_number(d)
    return Result(Status.FEASIBLE, solution=problem._solution(chosen), bound=cost / H,
                  message=f"greedy: {chosen.size} candidates, H({d}) = {H:.4f}")


def local_search(problem, *, time_limit=None, seed=None, threads=None, iterations: int = 50,
                  noise: float = 0.3) -> Result:
    """Greedy + redundancy removal, then re-greedy on randomly perturbed costs (seeded), keeping
    the cheapest cover found (``iterations`` restarts or until ``time_limit``)."""
    bad = problem._infeasible_result()
    if bad is not None:
        return bad
    t0 = time.perf_counter()
    rng = np.random.default_rng(seed if seed is not None else 0)
    best = problem.remove_redundant(problem.greedy_cover())
    best_cost = float(problem.costs[best].sum())
    done = 0
    for _ in range(int(iterations)):
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            break
        perturbed = problem.costs * rng.uniform(1 - noise, 1 + noise, problem.num_candidates)
        cand = problem.remove_redundant(problem.greedy_cover(perturbed))
        cost = float(problem.costs[cand].sum())
        done += 1
        if cost < best_cost - 1e-12:
            best, best_cost = cand, cost
    d = int(np.diff(problem.coverage.T.tocsr().indptr).max())
    return Result(Status.FEASIBLE, solution=problem._solution(best),
                  bound=float(problem.costs[problem.greedy_cover()].sum()) / harmonic_number(d),
                  message=f"greedy + redundancy removal, {done} perturbed restarts")


def lp_rounding(problem, *, time_limit=None, seed=None, threads=None, lp_method: str = "highs",
                verbose: bool = False) -> Result:
    """LP relaxation (bound) on an LP back-end; its support, redundancy-pruned, is a feasible cover."""
    bad = problem._infeasible_result()
    if bad is not None:
        return bad
    lp, _ = problem.compile(LinearProgram)
    r = solve(lp.relaxation(), lp_method, time_limit=time_limit, threads=threads, verbose=verbose)
    if r.status is not Status.OPTIMAL:
        return Result(r.status if r.status is not Status.FEASIBLE else Status.NO_SOLUTION,
                      message=f"LP relaxation: {r.message}")
    chosen = problem.remove_redundant(np.flatnonzero(r.solution > 1e-9))
    return Result(Status.FEASIBLE, solution=problem._solution(chosen), bound=float(r.objective),
                  message=f"LP relaxation {r.objective:.6g}; support rounding")
