"""The exact subset dynamic programme of small snapshots (Held–Karp over goal subsets per robot)."""

from __future__ import annotations

import numpy as np

from solvers import Result, Status

from ..exploration.strategies import held_karp_path, held_karp_table


def subset_dp(problem, *, time_limit=None, seed=None, threads=None):
    """Exact dynamic programme: Held–Karp per robot, then the best split of the goal set.

    ``f_r(S)`` is robot ``r``'s shortest route through the goal set ``S`` (Held–Karp);
    ``G_k(S) = min_{T ⊆ S} max(G_{k-1}(S \\ T), f_k(T))`` (``+`` for min-sum) over the robots.
    ``O(m·n·3^n)`` with vectorised submask enumeration; for small snapshots (``n ≤ 13``).
    """
    import time

    t0 = time.perf_counter()
    m, n = problem.m, problem.n
    RG, GG, GR = problem._blocks()
    full = 1 << n
    allm = np.arange(full)
    f = np.zeros((m, full))
    tables = []
    for r in range(m):
        if n == 0:
            tables.append(None)
            continue
        dp, parent = held_karp_table(RG[r], GG)
        tot = dp + GR[r][None, :]
        f[r, 1:] = tot[1:].min(axis=1)
        tables.append((tot, parent))
    combine = np.maximum if problem.objective == "minmax" else np.add
    G = f[0].copy()
    choice = np.zeros((m, full), dtype=np.int64)
    choice[0] = allm
    bits = [1 << b for b in range(n)]
    for k in range(1, m):
        newG = G.copy()          # T = empty: robot k stays idle
        ck = np.zeros(full, dtype=np.int64)
        for T in range(1, full):
            if time_limit is not None and time.perf_counter() - t0 > time_limit:
                return Result(Status.NO_SOLUTION, message="subset-dp: time limit reached")
            comp_bits = [b for b in bits if not T & b]
            U = np.zeros(1 << len(comp_bits), dtype=np.int64)
            idx = np.arange(U.size)
            for i, b in enumerate(comp_bits):
                U |= ((idx >> i) & 1) * b
            cand = combine(G[U], f[k, T])
            S = U | T
            better = cand < newG[S]
            newG[S[better]] = cand[better]
            ck[S[better]] = T
        G = newG
        choice[k] = ck
    # read the split back
    S = full - 1
    sets = [0] * m
    for k in range(m - 1, 0, -1):
        sets[k] = int(choice[k, S])
        S ^= sets[k]
    sets[0] = S
    routes = []
    for r in range(m):
        T = sets[r]
        if T == 0:
            routes.append([])
            continue
        tot, parent = tables[r]
        last = int(np.argmin(tot[T]))
        routes.append([problem.goals[g] for g in held_karp_path(parent, T, last)])
    value = float(G[full - 1])
    return Result(Status.OPTIMAL, solution=problem._solution(routes), bound=value,
                  message=f"subset-dp: optimum {value:.6g}")
