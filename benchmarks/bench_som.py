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
**CPU seconds** of this process (``time.process_time``; HiGHS runs with one thread; the fork guard of
``solve`` is switched off, ``NAVOPT_WALL_CLOCK_GUARD=0``, so the SOMs run and cache in this process):
the machine is shared and wall-clock times were 4–10× larger and erratic under its load.

``--part ablation`` runs A1's ablation switches (Tables 3-8 and the ``C* = 250`` winner restriction) on
the potholes goal sets and a generated rooms map, each row beside A1's set averages with a verdict;
``--part table11`` is A1 Table 11 (the modified SME in detail: steps, best step, last-step PDM, final
winner error, ``T_init``/``T_adapt``) with ``T_LK`` = LKH (elkai) on the same distance matrix, plus
seeded 68- and 282-goal subsets for the speed comparison at the thesis's n.

``--part speed`` times the SOMs before (commit ``SPEED_BEFORE``, extracted with ``git archive``) and
after the compiled kernels of issue 19 item 6, old and new code alternately in separate worker
processes (``--speed-worker``), on our sensing locations (101 goals at ρ = 2 m, 380 at 1 m) and
seeded subsets with the thesis's n (68, 282), beside A1 Tables 10/11.  Every timing here excludes
numba's compilation: each process first runs the SOMs once on a small problem of its own (the
compiled code is also cached on disk, ``cache=True``).

Usage: ``python benchmarks/bench_som.py [--quick] [--runs N] [--part ...]``; writes
``benchmarks/results/som.md`` (the sections not re-run are kept).
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
#: the source tree timed (``--part speed`` runs its "before" workers on an older commit's tree)
TREE = Path(os.environ.get("NAVOPT_BENCH_TREE", str(ROOT)))
sys.path.insert(0, str(TREE))
# the times here are CPU seconds of this process: solve() must not fork its time-limited calls into
# a child (solvers.guard), whose CPU time and geodesic caches this process would not see
os.environ["NAVOPT_WALL_CLOCK_GUARD"] = "0"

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


# ---- A1's ablations (Tables 3-8) and Table 11 ---------------------------------------------------
#: (table, column, method, options): every variant is the SME or the co-adaptive net with A1's switches
ABLATIONS = [
    ("3", "geodesic", "som", dict(refinement="va-1", winner="geodesic")),
    ("3", "euclid-pre", "som", dict(refinement="va-1", winner="euclid-pre")),
    ("3", "informed", "som", dict(refinement="va-1", winner="informed")),
    ("4", "beta-cond.", "som", dict(refinement="va-1", winner="informed", beta=True)),
    ("4", "approx.adapt+beta", "som", dict(refinement="va-1", winner="informed", beta=True, adaptation="approx")),
    ("5", "orig.+decreasing d", "som", dict(refinement="va-1", winner="informed", beta=True, rules="decreasing-d")),
    ("5", "Zhang-Bai-Hu", "som", dict(refinement="va-1", winner="informed", beta=True, rules="zhang-bai-hu")),
    ("6", "va-0", "som-modified", dict(refinement="va-0")),
    ("6", "va-1", "som-modified", dict(refinement="va-1")),
    ("6", "pa", "som-modified", dict(refinement="pa")),
    ("init", "first", "som-modified", dict(init="first")),
    ("init", "center", "som-modified", dict(init="center")),
    ("init", "dev", "som-modified", dict(init="dev")),
    ("init", "frame + Vieira", "som-modified", dict(init="frame", rules="vieira")),
    ("init", "MSNF on SME", "som-modified", dict(msnf=True)),
    ("7", "original", "coadaptive", dict(refinement="va-1")),
    ("7", "beta-cond.", "coadaptive", dict(refinement="va-1", beta=True)),
    ("7", "beta-cond.+MSNF", "coadaptive", dict(refinement="va-1", beta=True, msnf=True)),
    ("8", "orig a=0.05", "coadaptive", dict(alpha=0.05)),
    ("8", "orig a=0.1", "coadaptive", dict(alpha=0.1)),
    ("8", "orig a=0.2", "coadaptive", dict(alpha=0.2)),
    ("8", "MSNF a=0.05", "coadaptive", dict(msnf=True, alpha=0.05)),
    ("8", "MSNF a=0.1", "coadaptive", dict(msnf=True, alpha=0.1)),
    ("8", "MSNF a=0.2", "coadaptive", dict(msnf=True, alpha=0.2)),
    ("C*", "SME mod C*=250", "som-modified", dict(candidates=250)),
    ("C*", "CoA mod C*=250", "coadaptive-modified", dict(candidates=250)),
]
#: A1 Tables 3-8 (digest §2): PDM per set small / middle / large (None: not printed); Sp. for the speed claims
A1_PDM = {
    ("3", "geodesic"): (1.71, 4.94, 3.94), ("3", "euclid-pre"): (1.10, 4.77, 4.16), ("3", "informed"): (1.36, 4.61, 4.00),
    ("4", "beta-cond."): (1.29, 4.58, 4.03), ("4", "approx.adapt+beta"): (1.62, 5.23, 4.65),
    ("5", "orig.+decreasing d"): (4.53, 8.16, 3.99), ("5", "Zhang-Bai-Hu"): (5.71, 6.15, 9.21),
    ("6", "va-0"): (6.03, 6.93, 12.55), ("6", "va-1"): (5.62, 5.00, 4.44), ("6", "pa"): (5.96, 4.80, 4.33),
    ("7", "original"): (1.49, 6.28, 6.60), ("7", "beta-cond."): (1.33, 6.59, 6.64),
    ("7", "beta-cond.+MSNF"): (1.22, 4.56, 5.39),
    ("8", "orig a=0.05"): (2.59, 7.93, 7.43), ("8", "orig a=0.1"): (3.49, 8.36, 10.27), ("8", "orig a=0.2"): (4.31, 10.10, 23.05),
    ("8", "MSNF a=0.05"): (2.03, 5.30, 6.08), ("8", "MSNF a=0.1"): (2.59, 6.58, 6.94), ("8", "MSNF a=0.2"): (4.47, 7.87, 8.87),
}
A1_SP = {("3", "geodesic"): (1.2, 1.3, 1.3), ("3", "euclid-pre"): (2.0, 2.1, 2.2), ("3", "informed"): (2.0, 2.1, 2.1),
         ("4", "beta-cond."): (2.4, 3.3, 4.0), ("4", "approx.adapt+beta"): (2.4, 3.2, 3.9),
         ("5", "orig.+decreasing d"): (8.1, 7.6, 6.5), ("5", "Zhang-Bai-Hu"): (9.1, 21.3, 86.4),
         ("6", "va-0"): (9.8, 30.8, 116.5), ("6", "va-1"): (8.3, 22.2, 105.7), ("6", "pa"): (8.3, 20.7, 99.4)}
#: A1 Table 11 rows of the potholes instances: n, L_opt, L_best, Steps, S_best, PDM, PDM_last, Error, T, T_init, T_adapt, T_LK
A1_T11 = {"potholes": (17, 88.5, 91.78, 180, 7, 3.65, 4.01, 61.3482, 0.10, 0.074, 0.019, 0.001),
          "potholes_2": (68, 154.5, 163.13, 42, 16, 5.55, 5.58, 0.0007, 0.42, 0.119, 0.295, 0.028),
          "potholes_1": (282, 277.3, 295.51, 42, 17, 6.55, 6.56, 0.0008, 1.80, 0.633, 1.144, 0.233),
          "rooms": (22, 165.9, 172.83, 180, 9, 4.18, 4.81, 59.9355, 0.06, 0.021, 0.032, 0.091)}


def ablation_instances(quick: bool):
    """(name, set, problem): the potholes goal sets, a 22-goal rooms map (the thesis's 'rooms' has 22
    goals; ours is generated) and the equal-n subsets of potholes_2/potholes_1 (68, 282 goals)."""
    from instances.map_generators import rooms_map, uniform_goals

    out = [(name, "small" if p.n < 50 else "middle" if p.n < 200 else "large", p)
           for name, p in potholes_instances(quick)]
    rm = PolygonMap.from_dict(rooms_map(3, 3, seed=1))
    out.insert(1, ("rooms (generated)", "small", F.MultiGoalTour(rm, uniform_goals(rm, 22, seed=2))))
    return out


def equal_n(problem, k: int, seed: int = 0):
    """A k-goal subset (seeded) of an instance's goals: the thesis's n at our goal placement."""
    pick = np.sort(np.random.default_rng(seed).choice(problem.n, size=k, replace=False))
    return F.MultiGoalTour(problem.map, problem.goals[pick])


#: seconds of the exact reference of the ablation and Table 11 sections (potholes_1 proves in ~1 min idle)
REFERENCE_LIMIT = 600.0


def reference(p, limit: float = REFERENCE_LIMIT):
    t0 = time.process_time()
    ex = solve(p, "highs-bc", time_limit=limit, threads=1)
    return ex.objective, ex.status is Status.OPTIMAL, time.process_time() - t0


def ablation_tables(quick: bool, runs_small: int, runs_mid: int):
    insts = ablation_instances(quick)
    res = {}  # (table, column, set) -> list of (pdm, pdb, t)
    notes = []
    for name, kind, p in insts:
        opt, proven, t_ex = reference(p)
        notes.append(f"{name}: n = {p.n}, reference {opt:.3f} m ({'proven' if proven else f'NOT proven, {REFERENCE_LIMIT:g} s limit'}, "
                     f"{t_ex:.1f} s)")
        print(notes[-1], flush=True)
        runs = runs_small if kind == "small" else runs_mid if kind == "middle" else 1
        for table, col, method, opts in ABLATIONS:
            if kind == "large" and (method in ("som", "coadaptive") or table == "init"):
                continue  # minutes per run with the original rules at 380 goals
            if table == "C*" and kind == "small":
                continue  # C* = 250 >= m: no restriction
            L, T = [], []
            for seed in range(runs):
                t0 = time.process_time()
                r = solve(p, method, seed=seed, time_limit=300, **opts)
                T.append(time.process_time() - t0)
                assert r.verdict.feasible, (name, col)
                L.append(r.objective)
            L = np.array(L)
            res[(table, col, name)] = (pdev(L.mean(), opt), pdev(L.min(), opt), float(np.mean(T)), kind, runs)
            print(table, col, name, res[(table, col, name)], flush=True)
    sets = ["small", "middle", "large"]
    rows = ["| table | variant | set (instances, runs) | PDM % | PDB % | T [s CPU] | Sp. | A1 PDM % | A1 Sp. | verdict |",
            "|" + "---|" * 10]
    ref_t = {}
    for kind in sets:
        ts = [v[2] for (tb, col, nm), v in res.items() if tb == "3" and col == "geodesic" and v[3] == kind]
        ref_t[kind] = np.mean(ts) if ts else None
    for table, col, method, opts in ABLATIONS:
        for si, kind in enumerate(sets):
            vals = [(nm, v) for (tb, c, nm), v in res.items() if tb == table and c == col and v[3] == kind]
            if not vals:
                continue
            pdm = np.mean([v[0] for _, v in vals])
            pdb = np.mean([v[1] for _, v in vals])
            t = np.mean([v[2] for _, v in vals])
            sp = f"{ref_t[kind] / t:.1f}" if ref_t[kind] else ""
            a_pdm = A1_PDM.get((table, col), (None,) * 3)[si]
            a_sp = A1_SP.get((table, col), (None,) * 3)[si]
            verdict = ablation_verdict(pdm, a_pdm, vals[0][1][4])
            label = ", ".join(f"{nm}" for nm, _ in vals)
            rows.append(f"| {table} | {col} | {kind} ({label}; {vals[0][1][4]}) | {pdm:.2f} | {pdb:.2f} | {t:.2f} | {sp} | "
                        f"{'' if a_pdm is None else f'{a_pdm:.2f}'} | {'' if a_sp is None else f'{a_sp:.1f}'} | {verdict} |")
    return rows, notes


def ablation_verdict(pdm: float, a1_pdm, runs: int) -> str:
    """DESIGN.md's wording: never 'reproduced' here (other instances, fewer runs than A1's 20)."""
    if a1_pdm is None:
        return "no A1 number (not in Tables 3-8)"
    differs = f"differs in instances (A1: 5-8 maps per set) and runs ({runs} vs 20)"
    if abs(pdm - a1_pdm) <= 1.0:
        return f"analogue ({differs}); PDM within 1 point of A1's"
    return f"not reproduced: PDM ours {pdm:.2f} vs A1 {a1_pdm:.2f} ({differs})"


def table11(quick: bool):
    """A1 Table 11 (modified SME in detail) with T_LK = LKH (elkai) on the same matrix."""
    from solvers.forms import TourProblem

    insts = ablation_instances(quick)
    base = {nm: p for nm, _, p in insts}
    extra = []
    if "potholes_2" in base:
        extra.append(("potholes_2 (68 of 101)", equal_n(base["potholes_2"], 68)))
    if "potholes_1" in base:
        extra.append(("potholes_1 (282 of 380)", equal_n(base["potholes_1"], 282)))
    rows = ["| instance | n | L_opt [m] | L_best [m] | Steps | S_best | PDM % | PDM_last % | Error [m] | T [s] | "
            "T_init [s] | T_adapt [s] | T_LK [s] | T_adapt < T_LK | thesis (n, PDM, T, T_init, T_adapt, T_LK) |",
            "|" + "---|" * 15]
    for name, p in [(nm, p) for nm, _, p in insts] + extra:
        q = F.MultiGoalTour(p.map, p.goals)  # fresh: T_init measured
        q.visibility_graph  # excluded from T_init, as in A1 (41 ms for h2_2)
        t0 = time.process_time()
        q.distances
        oracle_for(q, "pa")
        t_init = time.process_time() - t0
        opt, proven, _ = reference(q)
        lk_t = []
        for seed in range(3):
            t0 = time.process_time()
            lk = solve(TourProblem(q.distances), "lkh", seed=seed)
            lk_t.append(time.process_time() - t0)
        t_lk = float(np.median(lk_t))
        Ls, last, steps, sbest, err, ta = [], [], [], [], [], []
        for seed in range(3):
            t0 = time.process_time()
            r = solve(q, "som-modified", seed=seed)
            ta.append(time.process_time() - t0)
            Ls.append(r.objective)
            last.append(r.raw["last_length"])
            steps.append(r.raw["epochs"])
            sbest.append(r.raw["best_epoch"])
            err.append(r.raw["error"])
        t_adapt = float(np.mean(ta))
        key = name.split(" ")[0]
        th = A1_T11.get(key)
        ths = "" if th is None else f"{th[0]}, {th[5]:.2f}, {th[8]:.2f}, {th[9]:.3f}, {th[10]:.3f}, {th[11]:.3f}"
        rows.append(f"| {name} | {q.n} | {opt:.2f}{'' if proven else ' *'} | {min(Ls):.2f} | {np.mean(steps):.0f} | "
                    f"{np.mean(sbest):.0f} | {pdev(np.mean(Ls), opt):.2f} | {pdev(np.mean(last), opt):.2f} | "
                    f"{np.mean(err):.4f} | {t_init + t_adapt:.2f} | {t_init:.3f} | {t_adapt:.3f} | {t_lk:.3f} | "
                    f"{'yes' if t_adapt < t_lk else 'no'} | {ths} |")
        print(rows[-1], flush=True)
    return rows


# ---- speed before/after the compiled kernels (issue 19 item 6) --------------------------------
#: the last commit before the numba kernels: the "before" of --part speed
SPEED_BEFORE = "509da1dbfd562ee752a3683364ce81b48e34c5da"
#: (method, n values) timed before and after; the originals before at n >= 282 once (minutes per run)
SPEED_CASES = [("som-modified", (68, 101, 282, 380)), ("coadaptive-modified", (68, 101, 282, 380)),
               ("som", (68, 101, 282)), ("coadaptive", (68, 101, 282))]
#: A1 Table 10 T [s] at the thesis's n (potholes_2: 68, potholes_1: 282); Table 11 splits the modified
#: SME's into (T, T_init, T_adapt)
THESIS_T = {("som", 68): 4.51, ("som-modified", 68): (0.42, 0.119, 0.295), ("coadaptive", 68): 1.39,
            ("coadaptive-modified", 68): 0.42, ("som", 282): 89.42, ("som-modified", 282): (1.80, 0.633, 1.144),
            ("coadaptive", 282): 17.44, ("coadaptive-modified", 282): 4.66}


def speed_instance(n: int, map_=None):
    """Our sensing locations (ρ = 2 m: 101 goals, 1 m: 380) or a seeded n-goal subset of them."""
    m = map_ or PolygonMap.read(shared_instances_dir() / "polygon_maps" / "potholes.txt")
    p = F.MultiGoalTour(m, sensing_locations(m, 2.0 if n <= 101 else 1.0))
    return p if n == p.n else equal_n(p, n)


def warm_up(methods=("som", "som-modified", "coadaptive", "coadaptive-modified", "som-inspection"), map_=None):
    """Run the SOMs once on a small problem of their own (12 goals on ``map_`` or the potholes map):
    numba compiles or loads its cache here, outside every timing."""
    base = shared_instances_dir()
    m = map_ or (PolygonMap.read(base / "polygon_maps" / "potholes.txt") if base is not None else
                 PolygonMap.rectangle(10, 10, holes=[[(4, 2), (6, 2), (6, 8), (4, 8)]]))
    p = F.MultiGoalTour(m, m.random_free_points(12, seed=1))
    for method in methods:
        solve(p, method, seed=0)


def speed_worker(method: str, n: int, seeds) -> dict:
    """One process's timings: T_init (goal matrix and the SOM's oracle, visibility graph excluded) and
    T_adapt per seed (CPU seconds), with the tour lengths."""
    m = PolygonMap.read(shared_instances_dir() / "polygon_maps" / "potholes.txt")
    solve(speed_instance(n, m), method, seed=0)  # warm-up on a copy of the instance (its own caches)
    p = speed_instance(n, m)
    p.visibility_graph
    t0 = time.process_time()
    p.distances
    oracle_for(p, "pa")
    t_init = time.process_time() - t0
    runs = []
    for seed in seeds:
        t0 = time.process_time()
        r = solve(p, method, seed=seed)
        runs.append((seed, time.process_time() - t0, repr(float(r.objective))))
    return {"t_init": t_init, "runs": runs}


def speed_table(quick: bool):
    cases = [("som-modified", (68,)), ("coadaptive-modified", (68,))] if quick else SPEED_CASES
    rounds = 1 if quick else 2
    before = Path(tempfile.mkdtemp(prefix="navopt-before-"))
    arch = subprocess.run(["git", "archive", SPEED_BEFORE, "formulations", "solvers", "instances"], cwd=ROOT,
                          capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(before)], input=arch, check=True)
    rows = ["| method | n | T_init [s] | T_adapt before [s] | T_adapt after [s] | speed-up | T after incl. T_init [s] | "
            "same tour | thesis T (T_init, T_adapt) [s] at this n | verdict |", "|" + "---|" * 10]
    for method, ns in cases:
        for n in ns:
            got = {"before": [], "after": []}
            for r in range(rounds):
                for which, tree in (("before", before), ("after", ROOT)):
                    once = which == "before" and method in ("som", "coadaptive") and n >= 282
                    if once and r > 0:
                        continue
                    seeds = "0" if once else "0,1,0"
                    env = dict(os.environ, NAVOPT_BENCH_TREE=str(tree))
                    out = subprocess.run([sys.executable, __file__, "--speed-worker", method, str(n), seeds], env=env,
                                         capture_output=True, text=True, check=True).stdout
                    got[which].append(json.loads(out.strip().splitlines()[-1]))
            rows.append(speed_row(method, n, got))
            print(rows[-1], flush=True)
    return rows


def speed_row(method, n, got) -> str:
    t_init = min(w["t_init"] for w in got["after"])
    tb = min(t for w in got["before"] for _, t, _ in w["runs"])
    ta = min(t for w in got["after"] for _, t, _ in w["runs"])
    lb = {s: L for w in got["before"] for s, _, L in w["runs"]}
    la = {s: L for w in got["after"] for s, _, L in w["runs"]}
    same = "yes" if all(la[s] == L for s, L in lb.items()) else "NO"
    th = THESIS_T.get((method, n))
    total = t_init + ta
    if th is None:
        ths, verdict = "", "no thesis time at this n"
    else:
        T = th[0] if isinstance(th, tuple) else th
        ths = f"{T:.2f}" + (f" ({th[1]:.3f}, {th[2]:.3f})" if isinstance(th, tuple) else "")
        if total <= T:
            verdict = (f"at or below: ours {total:.2f} s vs thesis {T:.2f} s (×{T / total:.1f} faster; analogue: our "
                       f"{n}-goal subset of the sensing locations, another machine)")
        else:
            verdict = f"not reproduced: ours {total:.2f} s vs thesis {T:.2f} s (×{total / T:.1f})"
    return (f"| {method} | {n} | {t_init:.3f} | {tb:.3f} | {ta:.3f} | ×{tb / ta:.1f} | {total:.2f} | {same} | {ths} | "
            f"{verdict} |")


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
ABLATION_TITLE = "## A1 ablations (Tables 3-8, C* = 250)"
T11_TITLE = "## A1 Table 11: the modified SME in detail, with LKH on the same matrix"
SPEED_TITLE = "## SOM speed before/after issue 19 item 6"
WRP_TITLE = "## som-wrp on the kernels"  # written by bench_som_wrp_speed.py


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small run: fewer runs and instances")
    ap.add_argument("--runs", type=int, default=None, help="runs per variant on the small instances")
    ap.add_argument("--time-limit", type=float, default=None, help="seconds per SOM run")
    ap.add_argument("--part", choices=["all", "potholes", "tsplib", "ablation", "table11", "speed"], default="all",
                    help="run one table only (the other is kept from the existing results file)")
    ap.add_argument("--speed-worker", nargs=3, metavar=("METHOD", "N", "SEEDS"),
                    help="internal: time one method in this process (for --part speed)")
    args = ap.parse_args(argv)
    if args.speed_worker:
        method, n, seeds = args.speed_worker
        print(json.dumps(speed_worker(method, int(n), [int(x) for x in seeds.split(",")])))
        return
    warm_up()  # numba compiles (or loads its cache) here, outside the timings
    quick = args.quick
    runs_small = args.runs or (2 if quick else 20)
    runs_mid, runs_large = (1, 1) if quick else (max(1, runs_small // 4), max(1, runs_small // 10))
    limit = args.time_limit or (20.0 if quick else 120.0)
    out = ROOT / "benchmarks" / "results" / "som.md"
    t0 = time.perf_counter()
    sections = {}
    if args.part in ("all", "potholes"):  # noqa: SIM102
        t1 = potholes_table(quick, runs_small, runs_mid, runs_large, limit)
        sections[POTHOLES_TITLE] = [POTHOLES_TITLE, "",
            "Exact optimum by `highs-bc` on the geodesic matrix (`*`: not proven within its limit). Our goal sets are "
            "not the thesis's (uniform 17 goals; sensing locations at ρ = 2 m, 1 m give other n), so compare PDMs, "
            "not lengths. `T` is the mean SOM time per run without the one-off geodesic precomputation; "
            "`T / T exact` is its ratio to the exact solve time of the same run; times are CPU seconds (one thread). Runs: seeds 0..runs−1; a run "
            f"stops at {limit:.0f} s with its best tour. Measured by `bench_som.py{' --quick' if quick else ''} "
            f"--part potholes` in {time.perf_counter() - t0:.0f} s on a shared 2-core machine, load average "
            f"{os.getloadavg()[0]:.1f} at the end (`uptime`). The SOMs run on the compiled kernels "
            "(`formulations.som.kernels`); numba's compilation is excluded (every SOM runs once on a small "
            "problem before the timings).", ""] + t1 + [""]
    t0 = time.perf_counter()
    if args.part in ("all", "tsplib"):
        t2 = tsplib_table(quick, 1 if quick else 2, limit)
        sections[TSPLIB_TITLE] = [TSPLIB_TITLE, "",
            "Tours evaluated with TSPLIB's rounding against the proven optimum (bestSolutions.txt). Measured by "
            f"`bench_som.py{' --quick' if quick else ''} --part tsplib` in {time.perf_counter() - t0:.0f} s.", ""] \
            + t2 + [""]
    load = os.getloadavg()
    if args.part == "ablation":
        t0 = time.perf_counter()
        rows, notes = ablation_tables(quick, 2 if quick else 10, 1 if quick else 3)
        sections[ABLATION_TITLE] = [ABLATION_TITLE, "",
            "The SME and the co-adaptive net with A1's switches (`formulations.som.switches`), each column as A1 "
            "Tables 3-8 define it (Tables 3-5: original SME with `va-1`; Table 6: modified SME; Tables 7-8: "
            "co-adaptive net). Sets as A1's: small n < 50, middle n < 200, large; ours are the potholes goal sets "
            "and a generated 3x3 rooms map with 22 uniform goals (the only polygon map in ../shared/instances is "
            "potholes), so every row is an analogue. PDM/PDB against `highs-bc` (" f"{REFERENCE_LIMIT:g} s limit; status below). "
            "`Sp.` = T(Table 3 geodesic) / T(variant) on the same set, A1's definition (A1 averages it per "
            "instance). The original rules and the co-adaptive net are not run on the large set (minutes per run). "
            f"CPU seconds; `bench_som.py --part ablation{' --quick' if quick else ''}` in "
            f"{time.perf_counter() - t0:.0f} s, load average {load[0]:.1f} at the start (`uptime`, 2 cores shared).",
            "", *rows, "", *[f"- {x}" for x in notes], ""]
    if args.part == "speed":
        t0 = time.perf_counter()
        rows = speed_table(quick)
        end = os.getloadavg()
        sections[SPEED_TITLE] = [SPEED_TITLE, "",
            f"The same runs before (commit {SPEED_BEFORE[:7]}: numpy/Python, FastPaths and ScalarPaths) and after the "
            "compiled kernels (`formulations.som.kernels`, numba), old and new code alternately in separate "
            "processes, on `potholes` goal sets: our sensing locations at ρ = 2 m (101 goals) and 1 m (380), and "
            "seeded subsets with the thesis's n (68 of 101, 282 of 380; `numpy.random.default_rng(0).choice`). "
            "`T_adapt` = the minimum CPU time (`time.process_time`, one thread) of "
            f"{'3' if quick else '6'} runs (seeds 0, 1, 0 in each of {'1 process' if quick else '2 processes'}; "
            "the originals before at n = 282: one run of seed 0 in one process, 9-19 s each) of `solve(p, method, seed)` after the "
            "one-off `T_init` (visibility graph excluded, as in A1: the goal matrix plus the SOM's vertex-goal "
            "paths; minimum over the processes). Numba's compile time and other one-off costs of a fresh process are "
            "excluded: every process first solves a copy of the instance (a separate problem object with its own "
            "caches; for the old code too), and the compiled code is also cached on disk (`cache=True`). `same tour`: "
            "before and after end with the same length, to the last bit, for every seed (the golden test "
            "`tests/formulations/test_som_golden.py` checks tours and lengths of 50 cases against records from "
            "before the first speed-ups). Thesis: A1 Tables 10/11 (C++, one 2 GHz Athlon core, 2011), T including "
            f"T_init. `bench_som.py --part speed{' --quick' if quick else ''}` on {time.strftime('%Y-%m-%d')} in {time.perf_counter() - t0:.0f} s "
            f"on a shared 2-core machine, load average {load[0]:.1f} at the start and {end[0]:.1f} at the end "
            "(`uptime`; other benchmark jobs ran at the same time, so CPU times are inflated by contention; the "
            "minimum is the least affected).", "", *rows, "",
            "`T_init`: the SOM's oracle reuses the goal matrix's goal-vertex visibility and the map's vertex-vertex paths "
            "(`ApproximatePaths(goal_paths=...)`, `VisibilityGraph.vertex_paths`, the latter computed inside this T_init), "
            "the same arrays bit for bit (`tests/formulations/test_shared_visibility.py`); before that sharing (commit 06d8cc2's "
            "run of this table) T_init was 0.22-0.23 s at n = 68 and 0.68-0.70 s at 282. `som-wrp`: next section.", ""]
    if args.part == "table11":
        t0 = time.perf_counter()
        rows = table11(quick)
        sections[T11_TITLE] = [T11_TITLE, "",
            "The modified SME (`pa`), 3 seeds per instance; `T_init` = the geodesic goal matrix and the SOM's "
            "vertex-goal paths (the thesis's `T_init`: paths from the goals to all map vertices); `T_adapt` = the "
            "SOM run; `T_LK` = LKH-3 (elkai, one run, default parameters; median of 3 seeds) on the same distance "
            "matrix, where the thesis ran Concorde's `linkern`; `Error` = the final largest winner-goal distance (A1's "
            "column is headed cm, but its converged values 0.0007-0.0008 match delta = 0.001 m, so we print metres); A1's claim is that SOM adaptation is cheaper "
            "than linkern in some cases (three in the text, four rows of Table 11). Rows `(68 of 101)` and "
            "`(282 of 380)` are seeded subsets of our sensing locations with the thesis's n, for the speed "
            "comparison at equal n. `*`: reference not proven within " f"{REFERENCE_LIMIT:g} s. CPU seconds (one thread); the SOMs "
            "run on the compiled kernels (`formulations.som.kernels`), whose numba compilation is excluded: the "
            "script first runs every SOM once on a small problem (and numba caches the code on disk). "
            f"`bench_som.py --part table11` in {time.perf_counter() - t0:.0f} s, load average {load[0]:.1f} at "
            f"the start and {os.getloadavg()[0]:.1f} at the end (`uptime`, 2 shared cores).", "", *rows, ""]
    old = _sections(out)  # read now: another part may have finished meanwhile
    text = ["# SOM variants against the exact optimum", "",
            "Written by `benchmarks/bench_som.py` (see its docstring for the protocol).", ""]
    for title in (POTHOLES_TITLE, TSPLIB_TITLE, SPEED_TITLE, WRP_TITLE, T11_TITLE, ABLATION_TITLE):
        text += sections.get(title) or old.get(title, [])
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text("\n".join(text).rstrip() + "\n")
    print("\n".join(text))


if __name__ == "__main__":
    main()
