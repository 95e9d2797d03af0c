"""The formulations of :class:`MultiRobotAssignment`: the mTSP tour form and the MILP (start, goal and end arcs,
ownership, MTZ orders, min-max arrival times with a heuristic big-M)."""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from solvers import LinearProgram, TourProblem

from ..exploration.strategies import hungarian_assignment, iterative_assignment


def compile_tour(problem):
    D = problem.distances.copy()
    fin = np.isfinite(D)
    D[~fin] = 10.0 * (D[fin].sum() + 1.0)
    tp = TourProblem(D, closed=problem.closed, salesmen=problem.m, depots=list(problem.robots),
                     minmax=problem.objective == "minmax")
    robots = problem.robots

    def decode(raw):
        routes = raw if problem.m > 1 else [raw]
        out = []
        for r, route in enumerate(routes):
            route = [int(v) for v in route]
            if route and route[0] == robots[r]:
                route = route[1:]
            if route and problem.closed and route[-1] == robots[r]:
                route = route[:-1]
            out.append([v for v in route if v not in robots])
        return problem._solution(out)

    return tp, decode


def compile_milp(problem):
    m, n = problem.m, problem.n
    RG, GG, GR = problem._blocks()
    minmax = problem.objective == "minmax"
    own = minmax or (problem.closed and len(set(problem.robots)) > 1)
    mn, nn = m * n, n * n
    o_s, o_x, o_e = 0, mn, mn + nn
    o_a = o_e + mn
    o_u = o_a + (mn if own else 0)
    o_t = o_u + n
    ncol = o_t + (n + 1 if minmax else 0)
    lo = np.zeros(ncol)
    hi = np.ones(ncol)
    integ = np.zeros(ncol, dtype=bool)
    integ[:o_u] = True
    lo[o_u:o_u + n], hi[o_u:o_u + n] = 1.0, max(n, 1)
    gi, hj = np.divmod(np.arange(nn), n)  # x[g, h] at o_x + g*n + h
    hi[o_x + np.flatnonzero(gi == hj)] = 0.0
    hi[o_s + np.flatnonzero(~np.isfinite(RG).ravel())] = 0.0
    hi[o_x + np.flatnonzero(~np.isfinite(GG).ravel())] = 0.0
    hi[o_e + np.flatnonzero(~np.isfinite(GR).ravel())] = 0.0
    RGf, GGf, GRf = (np.where(np.isfinite(A), A, 0.0) for A in (RG, GG, GR))
    c = np.zeros(ncol)
    rows, cols, vals, rlo, rhi = [], [], [], [], []
    nrow = [0]

    def add(r_idx, c_idx, v):
        rows.append(np.asarray(r_idx) + nrow[0])
        cols.append(np.asarray(c_idx))
        vals.append(np.broadcast_to(np.asarray(v, dtype=float), np.shape(c_idx)))

    def block(count, lower, upper, name):
        start = nrow[0]
        rlo.append(np.broadcast_to(np.asarray(lower, dtype=float), (count,)))
        rhi.append(np.broadcast_to(np.asarray(upper, dtype=float), (count,)))
        nrow[0] += count
        row_blocks[name] = slice(start, nrow[0])

    row_blocks: dict[str, slice] = {}
    r_of, g_of = np.divmod(np.arange(mn), n)
    # in-degree of each goal: sum_r s[r,g] + sum_h x[h,g] = 1
    add(g_of, o_s + np.arange(mn), 1.0)
    add(hj, o_x + np.arange(nn), 1.0)
    block(n, 1.0, 1.0, "in_degree")
    # out-degree: sum_h x[g,h] + sum_r e[r,g] = 1
    add(gi, o_x + np.arange(nn), 1.0)
    add(g_of, o_e + np.arange(mn), 1.0)
    block(n, 1.0, 1.0, "out_degree")
    # one start per robot, and as many ends as starts
    add(r_of, o_s + np.arange(mn), 1.0)
    block(m, -np.inf, 1.0, "one_start")
    add(r_of, o_s + np.arange(mn), 1.0)
    add(r_of, o_e + np.arange(mn), -1.0)
    block(m, 0.0, 0.0, "start_end_balance")
    off = np.flatnonzero(gi != hj)
    g_off, h_off = gi[off], hj[off]
    if own:
        k = np.arange(mn)
        add(k, o_s + k, 1.0)
        add(k, o_a + k, -1.0)
        block(mn, -np.inf, 0.0, "start_owned")
        add(k, o_e + k, 1.0)
        add(k, o_a + k, -1.0)
        block(mn, -np.inf, 0.0, "end_owned")
        add(g_of, o_a + k, 1.0)
        block(n, 1.0, 1.0, "one_owner")
        # x[g,h] + a[r,g] - a[r,h] <= 1 for every robot r and g != h
        q = off.size
        rr = np.repeat(np.arange(m), q)
        gg = np.tile(g_off, m)
        hh = np.tile(h_off, m)
        ridx = np.arange(m * q)
        add(ridx, o_x + gg * n + hh, 1.0)
        add(ridx, o_a + rr * n + gg, 1.0)
        add(ridx, o_a + rr * n + hh, -1.0)
        block(m * q, -np.inf, 1.0, "same_owner")
    # MTZ: u[g] - u[h] + n x[g,h] <= n - 1
    q = off.size
    ridx = np.arange(q)
    add(ridx, o_u + g_off, 1.0)
    add(ridx, o_u + h_off, -1.0)
    add(ridx, o_x + off, float(n))
    block(q, -np.inf, n - 1.0, "mtz")
    if minmax:
        M = problem._big_m()
        hi[o_t:o_t + n] = M
        lo[o_t + n], hi[o_t + n] = 0.0, np.inf
        c[o_t + n] = 1.0
        k = np.arange(mn)
        add(k, o_s + k, RGf.ravel())
        add(k, o_t + g_of, -1.0)
        block(mn, -np.inf, 0.0, "arrival_start")
        add(ridx, o_t + g_off, 1.0)
        add(ridx, o_t + h_off, -1.0)
        add(ridx, o_x + off, GGf.ravel()[off] + M)
        block(q, -np.inf, M, "arrival_chain")
        if problem.closed:
            add(k, o_t + g_of, 1.0)
            add(k, o_e + k, GRf.ravel() + M)
            add(k, np.full(mn, o_t + n), -1.0)
            block(mn, -np.inf, M, "longest_route")
        else:
            add(np.arange(n), o_t + np.arange(n), 1.0)
            add(np.arange(n), np.full(n, o_t + n), -1.0)
            block(n, -np.inf, 0.0, "longest_route")
    else:
        c[o_s:o_s + mn] = RGf.ravel()
        c[o_x:o_x + nn] = GGf.ravel()
        c[o_e:o_e + mn] = GRf.ravel()
    A = sp.csr_matrix((np.concatenate(vals), (np.concatenate(rows), np.concatenate(cols))), shape=(nrow[0], ncol))
    col_blocks = {"start": slice(o_s, o_s + mn), "next": slice(o_x, o_x + nn), "end": slice(o_e, o_e + mn),
                  "order": slice(o_u, o_u + n)}
    if own:
        col_blocks["owner"] = slice(o_a, o_a + mn)
    if minmax:
        col_blocks["arrival"] = slice(o_t, o_t + n)
        col_blocks["longest"] = slice(o_t + n, o_t + n + 1)
    lp = LinearProgram(c, A, np.concatenate(rlo), np.concatenate(rhi), lo, hi, integ, 0.0, col_blocks, row_blocks)
    goals = problem.goals

    def decode(x):
        s = x[o_s:o_s + mn].reshape(m, n) > 0.5
        nxt = x[o_x:o_x + nn].reshape(n, n) > 0.5
        routes = []
        for r in range(m):
            route = []
            g = int(np.argmax(s[r])) if s[r].any() else -1
            while g >= 0 and len(route) <= n:
                route.append(goals[g])
                g = int(np.argmax(nxt[g])) if nxt[g].any() else -1
            routes.append(route)
        return problem._solution(routes)

    return lp, decode


def big_m(problem) -> float:
    """An upper bound on the optimal longest route: the best of the round-based heuristics."""
    best = np.inf
    for fn in (iterative_assignment, hungarian_assignment):
        routes = problem._rounds(fn)
        if routes is not None:
            best = min(best, float(problem.route_lengths(routes).max()))
    if not np.isfinite(best):
        RG, GG, GR = problem._blocks()
        fin = np.concatenate([RG[np.isfinite(RG)], GG[np.isfinite(GG)], GR[np.isfinite(GR)]])
        best = float(fin.max(initial=0.0)) * (problem.n + 2)
    return best + 1e-6 * max(1.0, best)
