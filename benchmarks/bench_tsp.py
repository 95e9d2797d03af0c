"""TSPLIB benchmark of the tour back-ends (issue 4, item 7): exact ``"highs-bc"`` and the heuristics.

Two markdown tables, written to ``benchmarks/results/tsp.md``:

* **exact**: ``"highs-bc"`` on every shared TSPLIB instance with ``n <= --max-n`` (default 200):
  status, proven bound, seconds, against the anchor measured in the same run (one LKH run through
  elkai on the same matrix: the time a good heuristic needs, without proof);
* **heuristic**: PDM (percent deviation of the length from the proven optimum) and seconds of
  ``"2opt"``, ``"oropt"``, ``"ortools"`` and ``"lkh"`` on every instance with ``n <= --heuristic-max-n``
  (default 1002); the anchor is LKH (time ratios are against its time on the same instance).
  The SOM rows of the issue's table come from ``benchmarks/bench_som.py``.

Every tour is checked against the instance (a permutation, length recomputed with TSPLIB rounding).
Usage: ``python benchmarks/bench_tsp.py [--quick] [--part exact|heuristic|both] [--max-n 200]``.
"""

from __future__ import annotations

import argparse
import re
import statistics
import sys
import time
from pathlib import Path

import numpy as np

from instances.tsplib import read_tsplib, tsplib_instances
from solvers import Status, UnsupportedForm, solve

RESULTS = Path(__file__).resolve().parent / "results" / "tsp.md"
QUICK_EXACT = ["burma14", "ulysses16", "gr17", "bays29", "att48", "eil51", "berlin52", "st70", "kroA100", "ch150"]
QUICK_HEUR = ["att48", "eil51", "berlin52", "kroA100", "ch150", "a280", "pcb442"]


def lkh_options(n: int) -> dict:
    """One LKH run; the subgradient ascent is cut to 100 periods above n = 200 (LKH's default n/2
    costs ~30 s at n = 1002 on an explicit matrix, for the same tours here)."""
    return {"runs": 1, "initial_period": min(max(n // 2, 1), 100)}


def check(inst, order) -> int:
    assert sorted(order) == list(range(inst.n)), f"{inst.key}: not a permutation"
    if inst.fixed_edges:
        pos = {v: k for k, v in enumerate(order)}
        for a, b in inst.fixed_edges:
            assert abs(pos[a] - pos[b]) in (1, inst.n - 1), f"{inst.key}: fixed edge missing"
    return inst.tour_length(order)


def exact_table(files, time_limit: float) -> str:
    rows = []
    times = []
    proven = 0
    print(f"exact: {len(files)} instances", file=sys.stderr)
    for p in files:
        inst = read_tsplib(p)
        tp = inst.to_tour_problem()
        t0 = time.perf_counter()
        anchor = solve(tp, "lkh", seed=1, **lkh_options(inst.n))
        t_anchor = time.perf_counter() - t0
        check(inst, anchor.solution)
        t0 = time.perf_counter()
        r = solve(tp, "highs-bc", time_limit=time_limit, seed=0)
        t_bc = time.perf_counter() - t0
        length = check(inst, r.solution) if r.solution is not None else None
        opt = inst.optimal_tour_length
        ok = r.status is Status.OPTIMAL and length == opt
        proven += ok
        times.append(t_bc)
        gap = "" if r.gap is None else f"{100 * r.gap:.2f}"
        rows.append(f"| {inst.key} | {inst.n} | {inst.edge_weight_type} | {opt} | {r.status.name} | {length} | "
                    f"{r.bound if r.bound is None else int(round(r.bound))} | {gap} | {t_bc:.2f} | {t_anchor:.2f} | "
                    f"{t_bc / max(t_anchor, 1e-3):.1f} |")
        print(rows[-1], file=sys.stderr, flush=True)
    head = ["| instance | n | type | optimum | highs-bc status | length | bound | gap % | highs-bc s | LKH s (anchor) "
            "| bc / LKH time |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    summary = (f"\nProven optimal (status OPTIMAL and length = TSPLIB optimum): **{proven} / {len(files)}**; "
               f"highs-bc seconds: median **{statistics.median(times):.2f}**, mean {statistics.mean(times):.2f}, "
               f"max **{max(times):.2f}** (time limit {time_limit:g} s).\n")
    return "\n".join(head + rows) + "\n" + summary


METHODS = ["2opt", "oropt", "ortools", "lkh"]


def heuristic_table(files) -> str:
    rows = []
    pdm = {m: [] for m in METHODS}
    secs = {m: [] for m in METHODS}
    ratio = {m: [] for m in METHODS}
    lkh_cache: dict = {}

    def lkh_time(inst, tp):  # the anchor: LKH's time on this instance, measured first in this run
        return lkh_cache[inst.key]
    print(f"heuristic: {len(files)} instances", file=sys.stderr)
    for p in files:
        inst = read_tsplib(p)
        opt = inst.optimal_tour_length
        if opt is None:
            continue
        tp = inst.to_tour_problem()
        cells = []
        for m in ["lkh"] + [m for m in METHODS if m != "lkh"]:
            kw = {"seed": 1}
            if m == "lkh":
                kw.update(lkh_options(inst.n))
            elif m == "ortools":
                kw["time_limit"] = max(1.0, inst.n / 200)
            elif m == "oropt":
                kw["time_limit"] = 10.0
            t0 = time.perf_counter()
            try:
                r = solve(tp, m, **kw)
            except UnsupportedForm:  # OR-Tools takes no fixed edges (linhp318)
                continue
            s = time.perf_counter() - t0
            length = check(inst, r.solution)
            if m == "lkh":
                lkh_cache[inst.key] = s
            assert length >= opt, f"{m} beat the proven optimum on {inst.key}"
            d = 100.0 * (length - opt) / opt
            pdm[m].append(d)
            secs[m].append(s)
            ratio[m].append(s / max(lkh_time(inst, tp), 1e-3))
            cells.append((m, f"{d:.2f} | {s:.2f}"))
        cells = dict(cells)
        rows.append(f"| {inst.key} | {inst.n} | {opt} | " + " | ".join(cells.get(m, "— | —") for m in METHODS) + " |")
        print(rows[-1], file=sys.stderr, flush=True)
    head = ["| instance | n | optimum | " + " | ".join(f"{m} PDM % | {m} s" for m in METHODS) + " |",
            "|---|---|---|" + "---|---|" * len(METHODS)]
    mean_row = "| **mean** | | | " + " | ".join(f"**{np.mean(pdm[m]):.2f}** | {np.mean(secs[m]):.2f}" for m in METHODS) + " |"
    ratio_row = "| time / LKH (mean of ratios) | | | " + " | ".join(
        f" | {np.mean(ratio[m]):.2f}" for m in METHODS) + " |"
    note = ("\nlinhp318: the TSPLIB value 41345 is the Hamiltonian path, without its fixed edge (3869); the "
            "optimum column is the tour length 45214. "
            f"PDM = 100 (length − optimum) / optimum over {len(pdm['lkh'])} instances with a proven optimum "
            f"(ortools: {len(pdm['ortools'])}, it takes no fixed edges) "
            "(the shared `dsj1000.tsp` declares CEIL_2D while its reference optimum is for EUC_2D: left out). "
            "Settings: 2opt/oropt from the nearest-neighbour tour (seed 1 picks the first node), oropt capped "
            "at 10 s; ortools path-cheapest-arc + guided local search for max(1, n/200) s; lkh one run "
            "(`RUNS = 1`, `INITIAL_PERIOD = min(n/2, 100)`).\n")
    return "\n".join(head + rows + [mean_row, ratio_row]) + "\n" + note


def replace_section(text: str, name: str, body: str) -> str:
    start, end = f"<!-- {name} -->", f"<!-- /{name} -->"
    block = f"{start}\n{body}\n{end}"
    if start in text:
        return re.sub(re.escape(start) + r".*?" + re.escape(end), lambda _m: block, text, flags=re.S)
    return text.rstrip() + "\n\n" + block + "\n"


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a few small instances")
    ap.add_argument("--part", choices=["exact", "heuristic", "both"], default="both")
    ap.add_argument("--max-n", type=int, default=200, help="largest n for the exact table")
    ap.add_argument("--min-n", type=int, default=0, help="smallest n for the exact table")
    ap.add_argument("--heuristic-max-n", type=int, default=1002)
    ap.add_argument("--time-limit", type=float, default=120.0, help="seconds per highs-bc solve")
    ap.add_argument("--output", type=Path, default=RESULTS)
    args = ap.parse_args(argv)
    if not tsplib_instances():
        sys.exit("the shared TSPLIB folder (../shared/instances/tsplib) is absent")
    out = args.output.read_text() if args.output.exists() else "# TSPLIB: exact branch-and-cut and tour heuristics\n"
    stamp = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    mode = "quick" if args.quick else "full"
    if args.part in ("exact", "both"):
        files = [p for p in tsplib_instances(args.max_n) if read_tsplib(p).n >= args.min_n]
        if args.quick:
            files = [p for p in files if p.stem in QUICK_EXACT]
        table = exact_table(files, args.time_limit)
        title = (f"## Exact: highs-bc on TSPLIB, {args.min_n} <= n <= {args.max_n} ({mode} run, {stamp}, 2 shared cores)\n\n")
        print(title + table)
        out = replace_section(out, f"exact-{args.min_n}-{args.max_n}" if not args.quick else "exact-quick", title + table)
    if args.part in ("heuristic", "both"):
        files = tsplib_instances(args.heuristic_max_n)
        if args.quick:
            files = [p for p in files if p.stem in QUICK_HEUR]
        table = heuristic_table(files)
        title = f"## Heuristics on TSPLIB n <= {args.heuristic_max_n} ({mode} run, {stamp})\n\n"
        print(title + table)
        out = replace_section(out, "heuristic" if not args.quick else "heuristic-quick", title + table)
    args.output.parent.mkdir(parents=True, exist_ok=True)
    args.output.write_text(out)


if __name__ == "__main__":
    main()
