"""SOM variants of the thesis against the exact optimum: the potholes map and Euclidean TSPLIB.

Table 1 is an analogue of A1 Table 10 (and A2 Table 2 for the node creation/deletion schema) on the
thesis's potholes map with its three goal sets: ``potholes`` (17 goals; ours are uniform random,
the thesis's set is not published), ``potholes_2`` and ``potholes_1`` (sensing locations for a
visibility range of 2 m and 1 m; our placement gives other goal counts than the thesis's 68 and
282).  Lengths therefore differ from the thesis: compare the PDMs.  The anchor is the exact
optimum proven by ``"highs-bc"`` on the geodesic distance matrix, measured in the same run.

Table 2 runs the SOMs on Euclidean TSPLIB instances (the empty map), each tour evaluated with
TSPLIB's rounding against the proven optimum of ``bestSolutions.txt``.

Runs per variant (``--runs R``, default 20 as in the thesis): R on ``potholes``, R/4 on ``potholes_2``, R/10 on ``potholes_1``
and 2 on TSPLIB (fewer than the thesis's 20 to keep the run within minutes on a shared machine); the
original SME, the original co-adaptive net and A2's schema are skipped above 200 goals (minutes per
run in Python).

PDM = (mean length − optimum)/optimum · 100 %, PDB the same for the best run; T = mean seconds per
run, excluding the one-off geodesic precomputation (``T_init``, printed per instance).  All times are
**CPU seconds** of this process (``time.process_time``; HiGHS runs with one thread): the machine is
shared and wall-clock times were 4–10× larger and erratic under its load.

Usage: ``python benchmarks/bench_som.py [--quick] [--runs N]``; writes ``benchmarks/results/som.md``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import formulations as F  # noqa: E402
from formulations.geometry.polygon_map import PolygonMap
from formulations.geometry.partition import sensing_locations
from formulations.som.ring import oracle_for  # noqa: E402
from instances import shared_instances_dir  # noqa: E402
from solvers import Status, solve  # noqa: E402

VARIANTS = ["som", "som-modified", "coadaptive", "coadaptive-modified", "som-inspection"]
#: thesis PDM / PDB: A1 Table 10 (SME orig, SME mod, CoA orig, CoA mod) and A2 Table 2 ("Prop.")
THESIS = {
    "potholes": {"n": 17, "som": (1.11, 0.00), "som-modified": (3.65, 0.00), "coadaptive": (0.94, 0.00),
                 "coadaptive-modified": (1.99, 0.00), "som-inspection": (0.75, 0.00)},
    "potholes_2": {"n": 68, "som": (5.21, 3.37), "som-modified": (5.55, 3.54), "coadaptive": (4.97, 1.54),
                   "coadaptive-modified": (7.08, 4.19), "som-inspection": (4.43, 2.37)},
    "potholes_1": {"n": 282, "som": (5.97, 3.93), "som-modified": (6.55, 4.00), "coadaptive": (7.22, 4.89),
                   "coadaptive-modified": (8.82, 7.25), "som-inspection": (5.25, 3.82)},
}


def potholes_instances(quick: bool):
    base = shared_instances_dir()
    if base is None:
        return []
    m = PolygonMap.read(base / "polygon_maps" / "potholes.txt")
    out = [("potholes", F.MultiGoalTour(m, m.random_free_points(17, seed=17)))]
    out.append(("potholes_2", F.MultiGoalTour(m, sensing_locations(m, 2.0))))
    if not quick:
        out.append(("potholes_1", F.MultiGoalTour(m, sensing_locations(m, 1.0))))
    return out


def run_variant(problem, method, runs, evaluate, time_limit):
    """Lengths, mean CPU seconds per run, and how many runs hit the time limit."""
    lengths, times, limited = [], [], 0
    for seed in range(runs):
        t0 = time.process_time()
        r = solve(problem, method, seed=seed, time_limit=time_limit)
        times.append(time.process_time() - t0)
        assert r.status is Status.FEASIBLE and r.verdict.feasible, (method, r)
        limited += "time limit" in r.message
        lengths.append(evaluate(r))
    return np.array(lengths), float(np.mean(times)), limited


def pdev(length, opt):
    """Percent deviation from the optimum (0 within rounding of the optimum)."""
    v = (length - opt) / opt * 100
    return 0.0 if abs(v) < 1e-7 else v


def potholes_table(quick: bool, runs_small: int, runs_mid: int, runs_large: int, time_limit: float):
    rows, notes = [], []
    for name, p in potholes_instances(quick):
        t0 = time.process_time()
        p.distances
        oracle_for(p, "pa")
        t_init = time.process_time() - t0
        t0 = time.process_time()
        ex = solve(p, "highs-bc", time_limit=600, threads=1)
        t_exact = time.process_time() - t0
        if not ex.status.has_solution:
            print(f"{name}: highs-bc found no tour in its limit ({ex.status.name}); skipped", flush=True)
            continue
        opt = ex.objective
        proven = ex.status is Status.OPTIMAL
        bound = ex.bound if ex.bound is not None else float("nan")
        gap = "" if proven else f" (bound {bound:.3f}, gap {100 * (ex.gap or 0):.2f} %)"
        print(f"{name}: n = {p.n}, exact {ex.status.name} {opt:.3f}{gap} in {t_exact:.1f} s, T_init {t_init:.2f} s",
              flush=True)
        if not proven:
            notes.append(f"{name}: `highs-bc` stopped at its 600 s limit with tour {opt:.3f} m, bound "
                         f"{bound:.3f} m (gap {100 * (ex.gap or 0):.2f} %); PDMs there are against that tour.")
        runs = runs_small if p.n <= 30 else runs_mid if p.n <= 150 else runs_large
        for method in VARIANTS:
            if p.n > 200 and method in ("som", "coadaptive", "som-inspection"):
                continue  # minutes per run in Python (the thesis's C++ originals took 89 s on potholes_1)
            L, t, limited = run_variant(p, method, runs, lambda r: r.objective, time_limit)
            pdm, pdb = pdev(L.mean(), opt), pdev(L.min(), opt)
            th = THESIS[name][method]
            rows.append(f"| {name} | {p.n} ({THESIS[name]['n']}) | {opt:.2f}{'' if proven else ' *'} | {t_exact:.1f} | "
                        f"{method} | {runs}{' (' + str(limited) + ' hit limit)' if limited else ''} | {pdm:.2f} | "
                        f"{pdb:.2f} | {t:.2f} | {t / t_exact:.2f} | {th[0]:.2f} | {th[1]:.2f} |")
            print(rows[-1], flush=True)
    head = ["| instance | n (thesis n) | L_opt [m] | T exact [s CPU] | method | runs | PDM % | PDB % | T [s CPU] | "
            "T / T exact | thesis PDM % | thesis PDB % |", "|" + "---|" * 12]
    return head + rows + ([""] + notes if notes else [])


def tsplib_table(quick: bool, runs: int, time_limit: float):
    from instances.tsplib import read_tsplib

    base = shared_instances_dir()
    if base is None:
        return []
    names = ["eil51", "berlin52", "kroA100", "ch150"] if quick else \
        ["eil51", "berlin52", "st70", "kroA100", "ch150", "kroA200", "a280", "lin318", "pcb442", "rat783", "pr1002"]
    rows = []
    for name in names:
        inst = read_tsplib(base / "tsplib" / f"{name}.tsp")
        opt = inst.known_optimum
        coords = np.asarray(inst.coordinates, dtype=float)[:, :2]
        if inst.edge_weight_type != "EUC_2D" or len(np.unique(coords, axis=0)) < len(coords) or opt is None:
            continue
        p = F.MultiGoalTour(None, coords)
        for method in VARIANTS:
            if method in ("som", "coadaptive", "som-inspection") and inst.n > (150 if quick else 200):
                continue
            L, t, limited = run_variant(p, method, runs, lambda r: inst.tour_length(r.solution.order), time_limit)
            pdm, pdb = pdev(L.mean(), opt), pdev(L.min(), opt)
            rows.append(f"| {name} | {inst.n} | {opt} | {method} | {runs}"
                        f"{' (' + str(limited) + ' hit limit)' if limited else ''} | {pdm:.2f} | {pdb:.2f} | {t:.2f} |")
            print(rows[-1], flush=True)
    head = ["| instance | n | optimum | method | runs | PDM % | PDB % | T [s CPU] |", "|" + "---|" * 8]
    return head + rows


def _sections(path: Path) -> dict:
    """The tables of an earlier som.md by section title (to keep the part not re-run)."""
    if not path.exists():
        return {}
    out, key = {}, None
    for line in path.read_text().splitlines():
        if line.startswith("## "):
            key = line
            out[key] = [line]
        elif key is not None:
            out[key].append(line)
    return out


POTHOLES_TITLE = "## Potholes map (A1 Table 10, A2 Table 2)"
TSPLIB_TITLE = "## Euclidean TSPLIB (empty map)"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small run: fewer runs and instances")
    ap.add_argument("--runs", type=int, default=None, help="runs per variant on the small instances")
    ap.add_argument("--time-limit", type=float, default=None, help="seconds per SOM run")
    ap.add_argument("--part", choices=["all", "potholes", "tsplib"], default="all",
                    help="run one table only (the other is kept from the existing results file)")
    args = ap.parse_args(argv)
    quick = args.quick
    runs_small = args.runs or (2 if quick else 20)
    runs_mid, runs_large = (1, 1) if quick else (max(1, runs_small // 4), max(1, runs_small // 10))
    limit = args.time_limit or (20.0 if quick else 120.0)
    out = ROOT / "benchmarks" / "results" / "som.md"
    t0 = time.perf_counter()
    sections = {}
    if args.part in ("all", "potholes"):
        t1 = potholes_table(quick, runs_small, runs_mid, runs_large, limit)
        sections[POTHOLES_TITLE] = [POTHOLES_TITLE, "",
            "Exact optimum by `highs-bc` on the geodesic matrix (`*`: not proven within its limit). Our goal sets are "
            "not the thesis's (uniform 17 goals; sensing locations at ρ = 2 m, 1 m give other n), so compare PDMs, "
            "not lengths. `T` is the mean SOM time per run without the one-off geodesic precomputation; "
            "`T / T exact` is its ratio to the exact solve time of the same run; times are CPU seconds (one thread). Runs: seeds 0..runs−1; a run "
            f"stops at {limit:.0f} s with its best tour. Measured by `bench_som.py{' --quick' if quick else ''} "
            f"--part potholes` in {time.perf_counter() - t0:.0f} s on a shared 2-core machine.", ""] + t1 + [""]
    t0 = time.perf_counter()
    if args.part in ("all", "tsplib"):
        t2 = tsplib_table(quick, 1 if quick else 2, limit)
        sections[TSPLIB_TITLE] = [TSPLIB_TITLE, "",
            "Tours evaluated with TSPLIB's rounding against the proven optimum (bestSolutions.txt). Measured by "
            f"`bench_som.py{' --quick' if quick else ''} --part tsplib` in {time.perf_counter() - t0:.0f} s.", ""] \
            + t2 + [""]
    old = _sections(out)  # read now: another part may have finished meanwhile
    text = ["# SOM variants against the exact optimum", "",
            "Written by `benchmarks/bench_som.py` (see its docstring for the protocol).", ""]
    for title in (POTHOLES_TITLE, TSPLIB_TITLE):
        text += sections.get(title) or old.get(title, [])
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(text).rstrip() + "\n")
    print("\n".join(text))


if __name__ == "__main__":
    main()
