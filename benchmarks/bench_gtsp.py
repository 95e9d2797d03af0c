"""GTSPLIB benchmark of the generalised-TSP back-ends (issue 7, item 3): exact ``"gtsp"`` against LKH.

One markdown table, written to ``benchmarks/results/gtsp.md``: on the GTSPLIB / GLNS example files in
``../shared/instances/gtsp/glns_examples`` (``tiny``, ``39rat195``; the full run adds the larger
``test`` (266 nodes, asymmetric) and ``107si535`` with a time limit), three methods:

* ``gtsp-lkh`` (the anchor, measured first on every instance): the Noon–Bean transformation solved by
  LKH through elkai, a heuristic without proof;
* ``gtsp``: the exact branch-and-cut back-end on HiGHS, from its own heuristic incumbent;
* ``gtsp`` + LKH start: the same, given the anchor's tour as ``initial_tour`` (its seconds exclude
  the anchor's).

Columns: status, tour length, proven lower bound, gap of the length to the best-known value of
``glns_reference_bks.csv`` (``-`` where the file has none) and to the bound, seconds, and seconds
relative to the anchor on the same instance.  Every tour is checked against the instance (one node
of every cluster, length recomputed from the file's distances).
Usage: ``python benchmarks/bench_gtsp.py [--quick] [--time-limit 45]`` (the full run takes about 4 min).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from instances.gtsplib import gtsplib_best_known, read_gtsplib
from instances import shared_instances_dir
from solvers import Status, solve

RESULTS = Path(__file__).resolve().parent / "results" / "gtsp.md"
QUICK = ["tiny", "39rat195"]
FULL = ["tiny", "39rat195", "test", "107si535"]


def check(inst, order) -> float:
    """The length of ``order`` recomputed from the instance; asserts one node of every cluster."""
    owner = np.empty(inst.n, dtype=np.int64)
    for k, c in enumerate(inst.clusters):
        owner[c] = k
    assert sorted(owner[list(order)].tolist()) == list(range(len(inst.clusters))), f"{inst.name}: not a GTSP tour"
    t = np.asarray(order)
    return float(inst.distances[t, np.roll(t, -1)].sum())


def fmt(v) -> str:
    if v is None:
        return "-"
    return f"{v:.0f}" if float(v).is_integer() else f"{v:.2f}"


def table(names, time_limit: float) -> str:
    folder = shared_instances_dir() / "gtsp" / "glns_examples"
    bks = gtsplib_best_known()
    rows = []
    proven = []
    for name in names:
        path = folder / f"{name}.gtsp"
        if not path.is_file():
            print(f"skipping {name}: {path} is absent", file=sys.stderr)
            continue
        inst = read_gtsplib(path)
        tp = inst.tour_problem()
        best = bks.get(name)
        t0 = time.perf_counter()
        anchor = solve(tp, "gtsp-lkh", seed=1)
        t_anchor = time.perf_counter() - t0
        runs = [("gtsp-lkh (anchor)", anchor, t_anchor)]
        for label, kw in (("gtsp", {}), ("gtsp + LKH start", {"initial_tour": anchor.solution})):
            t0 = time.perf_counter()
            r = solve(tp, "gtsp", time_limit=time_limit, seed=0, **kw)
            runs.append((label, r, time.perf_counter() - t0))
        for label, r, secs in runs:
            length = check(inst, r.solution)
            to_best = "-" if best is None else f"{100 * (length - best) / best:.2f}"
            to_bound = "-" if r.bound is None else f"{100 * (length - r.bound) / length:.2f}"
            rows.append(f"| {name} | {inst.n} | {len(inst.clusters)} | {fmt(best)} | {label} | {r.status.name} | "
                        f"{fmt(length)} | {fmt(r.bound)} | {to_best} | {to_bound} | {secs:.2f} | "
                        f"{secs / max(t_anchor, 1e-3):.2f} |")
            print(rows[-1], file=sys.stderr, flush=True)
            if label == "gtsp":
                proven.append(f"{name}: {'proven optimal' if r.status is Status.OPTIMAL else r.status.name}"
                              f" {fmt(length)} in {secs:.1f} s")
    head = ["| instance | nodes | clusters | best known | method | status | length | bound | % over best known "
            "| % gap to bound | seconds | time / anchor |", "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    notes = (f"\n`gtsp` time limit {time_limit:g} s; bound = proven lower bound (the length itself when OPTIMAL); "
             "gap to bound = (length − bound) / length.  `gtsp`: " + "; ".join(proven) + ".\n")
    return "\n".join(head + rows) + "\n" + notes


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny and 39rat195 only")
    ap.add_argument("--time-limit", type=float, default=45.0, help="seconds per exact run (default 45)")
    args = ap.parse_args(argv)
    if shared_instances_dir() is None:
        print("../shared/instances is absent: nothing to benchmark", file=sys.stderr)
        return 1
    names = QUICK if args.quick else FULL
    t0 = time.perf_counter()
    text = ("# GTSPLIB: exact branch-and-cut `gtsp` against `gtsp-lkh`\n\n"
            f"Mode: {'quick' if args.quick else 'full'}; machine: 2 shared cores.\n\n"
            + table(names, args.time_limit)
            + f"\nTotal benchmark time {time.perf_counter() - t0:.0f} s.\n")
    print(text)
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
