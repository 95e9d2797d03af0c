"""Benchmark: uniform landmark selection (KDisjointPaths on window intervals).

For window instances with m = 10^3, 10^4, 10^5 windows and k = 1, 2, 3, every method's compile,
solve and total seconds, and in the same run the anchors: a direct OR-Tools ``SimpleMinCostFlow``
call and ``networkx.min_cost_flow`` on the node-split interval graph of the same windows (the
textbook reduction, with one arc per overlapping pair).  Ratios are total seconds over the raw
OR-Tools anchor of the same (m, k).  GREEDY is also timed at m = 10^6.

Usage: ``python benchmarks/bench_disjoint_paths.py [--quick] [--full]``; writes
``benchmarks/results/disjoint_paths.md``.  ``--full`` adds the slow anchors (networkx at 10^4,
OR-Tools node-split at 10^5).
"""

from __future__ import annotations

import argparse
import platform
import time
from pathlib import Path

import numpy as np

from formulations.disjoint_paths import KDisjointPaths
from formulations.common.windows import random_windows
from solvers import Status, solve

RESULTS = Path(__file__).resolve().parent / "results" / "disjoint_paths.md"
SLOW_AFTER = 5.0  # a method slower than this at some m runs only for k = 1 at larger m


def node_split_arrays(w, k):
    """Node-split interval graph: origin 0, goal 1, window u has in-node 2+2u and out-node 3+2u."""
    m = w.m
    u, v = w.overlap_arcs()
    win = np.arange(m)
    first = np.flatnonzero(w.start <= 0)
    last = np.flatnonzero(w.end >= w.length)
    tail = np.concatenate([2 + 2 * win, 3 + 2 * u, np.zeros(first.size, np.int64), 3 + 2 * last])
    head = np.concatenate([3 + 2 * win, 2 + 2 * v, 2 + 2 * first, np.ones(last.size, np.int64)])
    cost = np.concatenate([np.ones(m, np.int64), np.zeros(tail.size - m, np.int64)])
    return 2 + 2 * m, tail, head, cost


def anchor_ortools(w, k):
    from ortools.graph.python import min_cost_flow

    t0 = time.perf_counter()
    n, tail, head, cost = node_split_arrays(w, k)
    smcf = min_cost_flow.SimpleMinCostFlow()
    smcf.add_arcs_with_capacity_and_unit_cost(tail, head, np.ones(tail.size, np.int64), cost)
    supply = np.zeros(n, np.int64)
    supply[0], supply[1] = k, -k
    smcf.set_nodes_supplies(np.arange(n), supply)
    status = smcf.solve()
    dt = time.perf_counter() - t0
    ok = status == smcf.OPTIMAL
    return dt, (smcf.optimal_cost() if ok else None)


def anchor_networkx(w, k):
    import networkx as nx

    t0 = time.perf_counter()
    n, tail, head, cost = node_split_arrays(w, k)
    g = nx.DiGraph()
    g.add_node(0, demand=-k)
    g.add_node(1, demand=k)
    g.add_edges_from((int(a), int(b), {"capacity": 1, "weight": int(c)}) for a, b, c in zip(tail, head, cost))
    try:
        value = nx.min_cost_flow_cost(g)
    except nx.NetworkXUnfeasible:
        value = None
    return time.perf_counter() - t0, value


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="m = 10^3, 10^4 only")
    ap.add_argument("--full", action="store_true", help="also the slow anchors")
    ap.add_argument("--time-limit", type=float, default=120.0)
    args = ap.parse_args(argv)
    sizes = [10 ** 3, 10 ** 4] if args.quick else [10 ** 3, 10 ** 4, 10 ** 5]
    methods = ["greedy", "ssp", "highs", "scipy", "ortools", "networkx", "cvxpy", "pyomo"]
    rows = []
    too_slow: dict[str, int] = {}  # method -> the size at which it first took > SLOW_AFTER
    for m in sizes:
        w = random_windows(m, seed=m)
        for k in (1, 2, 3):
            p = KDisjointPaths.from_windows(w, k)
            run_or = m <= 10 ** 4 or args.full or k == 1
            a_or, opt_or = anchor_ortools(w, k) if run_or else (None, None)
            run_nx = m <= 10 ** 3 or (args.full and m <= 10 ** 4 and k == 2)
            a_nx, opt_nx = anchor_networkx(w, k) if run_nx else (None, None)
            rows.append(dict(m=m, k=k, method="anchor: OR-Tools node-split", status="OPTIMAL" if opt_or else "-",
                             objective=opt_or, compile=None, solve=a_or, total=a_or, anchor=a_or))
            if run_nx:
                rows.append(dict(m=m, k=k, method="anchor: networkx node-split", status="OPTIMAL" if opt_nx else "-",
                                 objective=opt_nx, compile=None, solve=a_nx, total=a_nx, anchor=a_or))
            available = p.methods()
            for meth in methods:
                if meth not in available or (k > 1 and too_slow.get(meth, m) < m):
                    continue
                t0 = time.perf_counter()
                p_fresh = KDisjointPaths.from_windows(w, k)  # compile is part of the measured time
                r = solve(p_fresh, meth, time_limit=args.time_limit)
                total = time.perf_counter() - t0
                if total > SLOW_AFTER:
                    too_slow.setdefault(meth, m)
                rows.append(dict(m=m, k=k, method=meth, status=r.status.name, objective=r.objective,
                                 compile=r.timings.get("compile", 0.0), solve=r.timings.get("solve"),
                                 total=total, anchor=a_or))
                if opt_or is not None and r.status is Status.OPTIMAL:
                    assert abs(r.objective - opt_or) < 1e-6, (meth, m, k, r.objective, opt_or)
            print(f"m={m} k={k} done", flush=True)
    # GREEDY at 10^6
    w6 = random_windows(10 ** 5 if args.quick else 10 ** 6, seed=6)
    for k in (1, 2, 3):
        t0 = time.perf_counter()
        r = solve(KDisjointPaths.from_windows(w6, k), "greedy")
        rows.append(dict(m=w6.m, k=k, method="greedy", status=r.status.name, objective=r.objective,
                         compile=0.0, solve=r.timings["solve"], total=time.perf_counter() - t0, anchor=None))
    lines = ["| m | k | method | status | objective | compile s | solve s | total s | × OR-Tools anchor |",
             "|---:|---:|---|---|---:|---:|---:|---:|---:|"]

    def f(x, nd=3):
        return "–" if x is None else f"{x:.{nd}f}"

    for r in rows:
        ratio = None if (r["anchor"] is None or r["total"] is None) else r["total"] / r["anchor"]
        obj = "–" if r["objective"] is None else f"{r['objective']:.0f}"
        lines.append(f"| {r['m']:,} | {r['k']} | {r['method']} | {r['status']} | {obj} | {f(r['compile'])} | "
                     f"{f(r['solve'])} | {f(r['total'])} | {f(ratio, 2)} |")
    header = (f"KDisjointPaths on random window instances (about 10 overlapping windows per window); "
              f"{platform.processor() or platform.machine()}, {time.strftime('%Y-%m-%d')}. "
              f"Methods slower than {SLOW_AFTER:.0f} s at one size run only for k = 1 at larger sizes; "
              f"'total' includes building the model and compiling it.")
    text = header + "\n\n" + "\n".join(lines) + "\n"
    print(text)
    if not args.quick:
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
