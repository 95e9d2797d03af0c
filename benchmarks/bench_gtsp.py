"""GTSPLIB benchmark of the generalised-TSP back-ends (issue 7 item 3, issue 19 items 3 and 5): exact
``"gtsp"`` against LKH, with the seconds of every instance.

One markdown table, written to ``benchmarks/results/gtsp.md`` row by row (a long run can be read while
it goes): for each instance

* ``gtsp-lkh`` (the anchor, measured first on every instance): the Noon–Bean transformation solved by
  LKH through elkai (RUNS = 5), a heuristic without proof;
* ``gtsp``: the exact branch-and-cut back-end on HiGHS (its first incumbent is LKH's with RUNS = 1,
  5 for asymmetric distances, included in its seconds) under ``--time-limit`` (``--long-limit``
  above 200 nodes); the notes give its search after the root (``tree`` or ``mip``), the root bound
  and the tree's node count.

Instances: the GTSPLIB / GLNS files in ``../shared/instances/gtsp/glns_examples`` (``tiny``,
``39rat195``; the full run adds ``test``, 266 nodes, asymmetric, and ``107si535``) and GTSPLIB-style
instances built from the TSPLIB files in ``../shared/instances/tsplib`` as GTSPLIB was built
(:func:`instances.gtsplib.gtsp_from_tsplib`: FST 1997's ``ceil(n/5)`` farthest-apart centres, nearest
centre; it reproduces 39rat195 from rat195 exactly).  ``known`` is the value of
``glns_reference_bks.csv`` (best known, most proven optimal by FST 1997); for a built instance it is
GTSPLIB's, which is the same instance only where the clustering matches (a proven optimum that
differs from it shows that it does not).

Columns: status, tour length, proven lower bound, gap of the length to the bound, seconds, the
anchor's length and seconds, seconds relative to the anchor, and the 1-minute load average
(``uptime``) when the row was written: the machine is shared.  Every tour is checked against the
instance (one node of every cluster, length recomputed from the distances).
Usage: ``python benchmarks/bench_gtsp.py [--quick] [--time-limit 120] [--long-limit 600]``.
"""

from __future__ import annotations

import argparse
import datetime
import os
import sys
import time
from pathlib import Path

import numpy as np

from instances import shared_instances_dir
from instances.gtsplib import gtsp_from_tsplib, gtsplib_best_known, read_gtsplib
from solvers import Status, solve

RESULTS = Path(__file__).resolve().parent / "results" / "gtsp.md"
FILES_QUICK = ["tiny", "39rat195"]
FILES_FULL = ["tiny", "39rat195", "test", "107si535"]
BUILT_QUICK = ["att48", "u159"]
BUILT_FULL = ["att48", "pr152", "u159", "si175", "brg180", "d198", "kroA200", "kroB200"]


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


def instances(quick: bool):
    root = shared_instances_dir()
    for name in FILES_QUICK if quick else FILES_FULL:
        path = root / "gtsp" / "glns_examples" / f"{name}.gtsp"
        if path.is_file():
            yield "GTSPLIB file", read_gtsplib(path)
        else:
            print(f"skipping {name}: {path} is absent", file=sys.stderr)
    for name in BUILT_QUICK if quick else BUILT_FULL:
        path = root / "tsplib" / f"{name}.tsp"
        if path.is_file():
            yield f"built from {name}", gtsp_from_tsplib(path)
        else:
            print(f"skipping {name}: {path} is absent", file=sys.stderr)


HEAD = ["| instance | source | nodes | clusters | known | status | length | bound | % gap to bound | seconds "
        "| anchor length | anchor s | time / anchor | load |",
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]


def run(quick: bool, time_limit: float, long_limit: float, write) -> list[str]:
    known = gtsplib_best_known()
    rows, notes = [], []
    for source, inst in instances(quick):
        tp = inst.tour_problem()
        t0 = time.perf_counter()
        anchor = solve(tp, "gtsp-lkh", seed=1)
        t_anchor = time.perf_counter() - t0
        limit = time_limit if inst.n <= 200 else long_limit
        t0 = time.perf_counter()
        r = solve(tp, "gtsp", time_limit=limit, seed=0)
        secs = time.perf_counter() - t0
        a_len = check(inst, anchor.solution)
        length = None if r.solution is None else check(inst, r.solution)
        best = known.get(inst.name)
        gap = "-" if r.bound is None or length is None else f"{100 * (length - r.bound) / length:.3f}"
        load = os.getloadavg()[0]
        rows.append(f"| {inst.name} | {source} | {inst.n} | {len(inst.clusters)} | {fmt(best)} | {r.status.name} | "
                    f"{fmt(length)} | {fmt(r.bound)} | {gap} | {secs:.1f} | {fmt(a_len)} | {t_anchor:.1f} | "
                    f"{secs / max(t_anchor, 1e-3):.2f} | {load:.1f} |")
        if r.status is Status.OPTIMAL:
            verdict = f"proven optimal {fmt(length)} in {secs:.1f} s"
            if best is not None:
                verdict += " (= GTSPLIB's value)" if length == best else f" (GTSPLIB's {fmt(best)}: a different instance)"
        else:
            verdict = (f"not proven within {limit:g} s: {r.status.name} {fmt(length)}, bound {fmt(r.bound)} "
                       + (f"({r.message}) " if r.solution is None else "") +
                       f"(gap {gap} %, termination {r.termination!r}, returned after {secs:.1f} s, "
                       f"wall-clock bound {1.1 * limit + 1:g} s)")
        mt = r.metrics or {}
        if "search" in mt:
            verdict += (f"; root bound {fmt(round(mt['root_bound'], 2))}, then the {mt['search']}"
                        + (f" ({mt['nodes']} nodes)" if "nodes" in mt else f" ({mt.get('mip_rounds', 0)} MIP rounds)"))
        notes.append(f"* {inst.name}: {verdict}.")
        print(rows[-1], file=sys.stderr, flush=True)
        write(rows, notes)
    return rows


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="tiny, 39rat195, 10att48 and 32u159 only")
    ap.add_argument("--time-limit", type=float, default=120.0, help="seconds per exact run up to 200 nodes")
    ap.add_argument("--long-limit", type=float, default=600.0, help="seconds per exact run above 200 nodes")
    args = ap.parse_args(argv)
    if shared_instances_dir() is None:
        print("../shared/instances is absent: nothing to benchmark", file=sys.stderr)
        return 1
    t0 = time.perf_counter()
    start_load = " / ".join(f"{v:.1f}" for v in os.getloadavg())

    # the readings written by hand below the generated table ("## ..." sections) are kept across runs
    old = RESULTS.read_text() if RESULTS.is_file() else ""
    readings = old[old.index("\n## ") + 1:] if "\n## " in old else ""

    def write(rows, notes, done=False):
        text = ("# GTSPLIB: exact branch-and-cut `gtsp` against `gtsp-lkh`\n\n"
                f"Run {datetime.date.today().isoformat()}, mode {'quick' if args.quick else 'full'}; machine: "
                f"2 cores shared with other jobs, load average (1/5/15 min) {start_load} at the start "
                "(the `load` column: the 1-minute average when the row was written).  `gtsp` time limit "
                f"{args.time_limit:g} s up to 200 nodes, {args.long_limit:g} s above.\n\n"
                + "\n".join(HEAD + rows) + "\n\n"
                "bound = proven lower bound (the length itself when OPTIMAL); gap to bound = "
                "(length − bound) / length; seconds = the whole `solve` call (LKH's first incumbent included); "
                "anchor = `gtsp-lkh` (RUNS = 5) on the same instance in the same run.\n\n"
                + "\n".join(notes) + "\n"
                + (f"\nTotal benchmark time {time.perf_counter() - t0:.0f} s.\n" if done else "\n(running)\n")
                + ("\n" + readings if readings else ""))
        RESULTS.parent.mkdir(parents=True, exist_ok=True)
        RESULTS.write_text(text)
        return text

    notes_box: list = []

    def write_rows(rows, notes):
        notes_box[:] = [rows, notes]
        write(rows, notes)

    run(args.quick, args.time_limit, args.long_limit, write_rows)
    print(write(*notes_box, done=True) if notes_box else "no instance found")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
