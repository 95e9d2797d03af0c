"""Localizing a robot with minimum travel (seed 002, issue 15): stages, strategies, bounds.

For each polygon family and ``k``: vertices ``n``, reflex vertices ``r``, ``k = |H|``, cells of the
overlay arrangement, ``|Q|`` and ``|Q'|``, seconds per stage (hypothesis generation, arrangement,
reference points, MDLR), the weighted height of every strategy's tree and of the exact optimal tree
(k <= 6, where it finishes within its limit), the optimal verification tour ``d`` of the true start,
and the measured ratios against the paper's bounds:

* ``MDL trip/(k-1)d`` — the worst over ``H`` of MDL's travel (with return) over ``(k-1) d``
  (Theorem 5.2 says <= 1; MDLR the same, Theorem 5.4);
* ``MDL/opt`` — MDL's weighted height over the optimal tree's (Corollary 5.3 says <= 2(k-1));
* the anchor of every ratio is measured in the same run (``d`` by the exact covering DP; the
  optimal tree by exact search over the same reference points).

Fig. 4.2's hallway: the cell count of the arrangement against ``k`` with a least-squares exponent
(the paper proves Ω(k^5) asymptotically).  Theorem 3.1's staircase: the optimal tree height against
``(2l + row)·h'`` with ``h'`` the brute-force ADT optimum.

Usage: ``python benchmarks/bench_localization.py [--quick]``; writes ``benchmarks/results/localization.md``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from formulations.localization import (adt_height, adt_staircase, comb_staircase, four_rooms, hallway_polygon,
                                       office_polygon, two_rooms)

RESULTS = Path(__file__).resolve().parent / "results" / "localization.md"
STRATEGIES = ["mdl", "mdlr", "nearest-informative", "information-per-metre"]


def measure(name, make, exact_limit=60.0, max_q_exact=1500):
    t0 = time.perf_counter()
    p = make()
    t_make = time.perf_counter() - t0
    t0 = time.perf_counter(); hs = p.hypothesis_set; t_h = time.perf_counter() - t0
    t0 = time.perf_counter(); A = p.arrangement; t_a = time.perf_counter() - t0
    t0 = time.perf_counter(); Q = p.reference_points; _ = p.reduced_indices; t_q = time.perf_counter() - t0
    row = dict(name=name, n=p.map.n_vertices, r=hs.reflex, k=p.k, cells=len(A), Q=len(Q), Qr=len(p.reduced_indices),
               t_h=t_h + t_make, t_a=t_a, t_q=t_q)
    res = {}
    for m in STRATEGIES:
        t0 = time.perf_counter()
        res[m] = p.solve(m)
        row[f"t_{m}"] = time.perf_counter() - t0
    row["t_mdlr"] = row["t_mdlr"]
    if p.k <= 6 and len(Q) <= max_q_exact:
        t0 = time.perf_counter()
        r = p.solve("exact", time_limit=exact_limit)
        row["t_exact"] = time.perf_counter() - t0
        res["exact"] = r if r.status.has_solution else None
    else:
        res["exact"] = None
    k = p.k
    mdl = res["mdl"].solution
    d_all = np.array(mdl.metrics.get("d_all", [0.0]))
    for m in STRATEGIES + ["exact"]:
        row[m] = None if res[m] is None else res[m].objective
    row["d"] = mdl.metrics["d"]
    if k > 1:
        for m in ("mdl", "mdlr"):
            trips = np.array(res[m].solution.metrics["round_trips"])
            row[f"{m}_ratio"] = float((trips / ((k - 1) * d_all)).max())
        row["ni_ratio"] = float((np.array(res["nearest-informative"].solution.metrics["round_trips"]) / ((k - 1) * d_all)).max())
        row["mdl_opt"] = None if res["exact"] is None else row["mdl"] / row["exact"]
    else:
        row["mdl_ratio"] = row["mdlr_ratio"] = row["ni_ratio"] = 0.0
        row["mdl_opt"] = None
    row["verified"] = all(res[m].verdict.feasible for m in STRATEGIES) and (res["exact"] is None or res["exact"].verdict.feasible)
    return row, p


def fmt(v, nd=3):
    if v is None:
        return "–"
    if isinstance(v, float):
        return f"{v:.{nd}g}"
    return str(v)


def main(quick: bool):
    load = open("/proc/loadavg").read().split()[:3]
    cases = [("two rooms (Fig. 2.1)", two_rooms), ("four rooms (Fig. 2.2-style)", four_rooms)]
    cases += [(f"hallway k={k} (Fig. 4.2)", lambda k=k: hallway_polygon(k)) for k in ((2, 3) if quick else (2, 3, 4))]
    cases += [(f"comb staircase k={k} (Fig. 5.2 analogue)", lambda k=k: comb_staircase(k)) for k in ((2,) if quick else (2, 3))]
    offices = [(6, 1)] if quick else [(6, 1), (8, 0), (12, 2)]
    cases += [(f"office {n} rooms seed {s}", lambda n=n, s=s: office_polygon(n, seed=s)) for n, s in offices]
    rows = []
    for name, make in cases:
        t0 = time.perf_counter()
        row, p = measure(name, make)
        rows.append(row)
        print(f"{name}: k={row['k']} cells={row['cells']} |Q|={row['Q']} mdl={fmt(row['mdl'])} exact={fmt(row['exact'])} "
              f"({time.perf_counter() - t0:.1f} s)", flush=True)
    # Theorem 3.1 staircases
    adt_cases = [[[1, 0], [0, 1]], [[1, 0], [0, 1], [0, 0]]] if quick else [[[1, 0], [0, 1]], [[1, 0], [0, 1], [0, 0]],
                                                                             [[1, 1], [1, 0], [0, 1]]]
    adt_rows = []
    single = adt_staircase([[1, 0], [0, 1]], d=2.0).solve("exact").objective      # one test: reach l + lateral
    for T in adt_cases:
        h = adt_height(T)
        p = adt_staircase(T, d=2.0)
        t0 = time.perf_counter()
        r = p.solve("exact", time_limit=120)
        step = 2 * single + 0.5
        adt_rows.append(dict(T=T, h=h, k=p.k, opt=r.objective if r.status.has_solution else None, step=step,
                             ok=r.status.has_solution and (h - 1) * step < r.objective <= h * step,
                             t=time.perf_counter() - t0))
        print(f"ADT {T}: h'={h} opt={fmt(adt_rows[-1]['opt'])}", flush=True)
    hall = [r for r in rows if r["name"].startswith("hallway")]
    ks = np.array([r["k"] for r in hall], dtype=float)
    cells = np.array([r["cells"] for r in hall], dtype=float)
    slope = float(np.polyfit(np.log(ks), np.log(cells), 1)[0]) if len(ks) >= 2 else float("nan")

    lines = ["# Localization with minimum travel (seed 002)", "",
             f"Generated by `benchmarks/bench_localization.py{' --quick' if quick else ''}`; load average "
             f"{' '.join(load)} on {os.cpu_count()} cores (shared machine: timings are indicative).", "",
             "Travel: weighted height (Def. 2.3, no final return) of each strategy's tree in metres; `d` the optimal "
             "verification tour of the true start (exact covering DP over the reference points of its translate); "
             "`MDL trip/(k-1)d` the worst over H of MDL's travel with return over (k-1)·d (Theorem 5.2: ≤ 1); "
             "`MDLR` the same (Theorem 5.4); `NI` the nearest-informative strategy; `MDL/opt` MDL's height over the "
             "exact optimal tree's (Corollary 5.3: ≤ 2(k-1)). Exact: optimal among trees probing at Q (k ≤ 6, |Q| ≤ 1500, 60 s; – where skipped or stopped).", "",
             "| instance | n | r | k | cells | \\|Q\\| | \\|Q'\\| | t_H s | t_A s | t_Q s | t_MDLR s | MDL | MDLR | NI | IPM | exact | d | MDL trip/(k-1)d | MDLR trip/(k-1)d | NI trip/(k-1)d | MDL/opt | 2(k-1) | verified |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in rows:
        lines.append("| " + " | ".join(fmt(x) for x in (
            r["name"], r["n"], r["r"], r["k"], r["cells"], r["Q"], r["Qr"], r["t_h"], r["t_a"], r["t_q"], r["t_mdlr"],
            r["mdl"], r["mdlr"], r["nearest-informative"], r["information-per-metre"], r["exact"], r["d"],
            r["mdl_ratio"], r["mdlr_ratio"], r["ni_ratio"], r["mdl_opt"], float(2 * (r["k"] - 1)), r["verified"])) + " |")
    lines += ["", f"Fig. 4.2 hallway: cells {cells.astype(int).tolist()} for k = {ks.astype(int).tolist()}; "
              f"least-squares exponent of cells ~ k^a: a = {slope:.2f} (the paper: Ω(k^5) as k grows; "
              f"small k only, so this is the measured growth at these sizes, not an asymptotic estimate).", "",
              "Theorem 3.1 staircase (ADT instance → polygon; `step` = 2l + row width with l the cost of one test "
              "measured on the 2-object staircase; the theorem's reduction holds when (h'-1)·step < opt ≤ h'·step):", "",
              "| tests (objects × tests) | h' (brute force) | k | optimal tree | (h'-1)·step | h'·step | holds | s |",
              "|---|---|---|---|---|---|---|---|"]
    for a in adt_rows:
        lines.append(f"| {a['T']} | {a['h']} | {a['k']} | {fmt(a['opt'])} | {fmt((a['h'] - 1) * a['step'])} | "
                     f"{fmt(a['h'] * a['step'])} | {a['ok']} | {a['t']:.1f} |")
    RESULTS.write_text("\n".join(lines) + "\n")
    print("\n".join(lines))


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    main(ap.parse_args().quick)
