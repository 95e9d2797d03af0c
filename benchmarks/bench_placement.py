"""Benchmark: landmark placement (paper 001, Beinhofer et al.) and OR-Library set cover.

Tables (all measured in the same run):

1. Robust placement on random six-goal trajectories in 15 m × 15 m (§VI-B), k = 0 and 1: seconds per
   selected set of the lazy greedy, and objective evaluations of lazy vs plain greedy (the plain greedy
   of Algorithm 1 is the anchor); the paper's 28 min 27 s per set is quoted for scale.
2. Sizes selected on the sweeping and surveillance scenes for k = 0, 1, 2 beside the paper's numbers.
3. Monte-Carlo check (§VI-A): EKF simulations of the non-linear robot with the worst subsets of k
   landmarks hidden; maximum simulated trace vs ε = 0.05.
4. Greedy vs random vs grid with the same number of landmarks on the random trajectories (§VI-B).
5. OR-Library set cover: HiGHS MILP seconds per class and whether the proven optimum is reached, with
   the greedy's and the local search's gaps (the greedy's time is the anchor).

Usage: ``python benchmarks/bench_placement.py [--quick | --full]``; writes ``benchmarks/results/placement.md``.
The default run takes about 5 min of CPU; ``--full`` (2 OR-Library instances per class, 3 worst hidden
subsets per scene) about twice that.
The scenes are not given numerically in the paper; they are built to its description (see
:mod:`formulations.landmark_placement`).
"""

from __future__ import annotations

import argparse
import os
import platform
import time
from pathlib import Path

import numpy as np

import formulations as F
from instances import shared_instances_dir
from solvers import Status, solve

RESULTS = Path(__file__).resolve().parent / "results" / "placement.md"
PAPER_SECONDS = 28 * 60 + 27
PAPER_SIZES = {("sweeping", 0): 10, ("sweeping", 1): 15, ("sweeping", 2): 19,
               ("surveillance", 0): 12, ("surveillance", 1): 20, ("surveillance", 2): 27}
OPTIMA = {"4": [429, 512, 516, 494, 512, 560, 430, 492, 641, 514],
          "5": [253, 302, 226, 242, 211, 213, 293, 288, 279, 265],
          "6": [138, 146, 145, 131, 161], "A": [253, 252, 232, 234, 236], "B": [69, 76, 80, 79, 72],
          "C": [227, 219, 243, 219, 215], "D": [60, 66, 72, 62, 61], "E": [5]}


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def random_trajectories(seeds, ks):
    rows, sets, sizes = [], {}, {k: [] for k in ks}
    for seed in seeds:
        for k in ks:
            m = F.random_trajectory_scene(seed, k)
            t0 = time.perf_counter()
            lazy = solve(m, "greedy", lazy=True)
            t_lazy = time.perf_counter() - t0
            t0 = time.perf_counter()
            plain = solve(m, "greedy", lazy=False)
            t_plain = time.perf_counter() - t0
            ev_l, ev_p = lazy.raw["objective_evaluations"], plain.raw["objective_evaluations"]
            sets[(seed, k)] = (m, lazy.solution.chosen)
            sizes[k].append(len(lazy.solution.chosen))
            rows.append([seed, k, len(lazy.solution.chosen), len(plain.solution.chosen), f"{t_lazy:.1f}",
                         f"{t_plain:.1f}", ev_l, ev_p, f"{ev_p / ev_l:.1f}×", f"{PAPER_SECONDS / t_lazy:.0f}×"])
    avg = {k: float(np.mean(v)) for k, v in sizes.items()}
    return rows, sets, avg


def paper_scenes(ks):
    rows, sets = [], {}
    for name, build in (("sweeping", F.sweeping_scene), ("surveillance", F.surveillance_scene)):
        for k in ks:
            m = build(k)
            t0 = time.perf_counter()
            r = solve(m, "greedy")
            dt = time.perf_counter() - t0
            sets[(name, k)] = (m, r.solution.chosen)
            rows.append([name, k, m.num_candidates, m.trajectory.num_steps, len(r.solution.chosen),
                         PAPER_SIZES[(name, k)], f"{m.worst_case(r.solution.chosen)[0] + 0.05:.4f}", f"{dt:.1f}"])
    return rows, sets


def monte_carlo_rows(sets, runs, worst):
    rows = []
    for (name, k), (m, chosen) in sets.items():
        t0 = time.perf_counter()
        res = m.monte_carlo_check(chosen, runs=runs, missing=worst)
        dt = time.perf_counter() - t0
        top = max(res, key=lambda r: r["mc_max_trace"])
        rows.append([name, k, len(chosen), len(res), f"{max(r['linearised_max_trace'] for r in res):.4f}",
                     f"{top['mc_max_trace']:.4f}", f"{max(r['deviation_q99'] for r in res):.3f}",
                     "yes" if all(r["below_epsilon"] for r in res) else "no", f"{dt:.1f}"])
    return rows


def baselines(sets, runs):
    acc = {}
    for (seed, k), (m, chosen) in sets.items():
        n = len(chosen)
        for meth in ("greedy", "random", "grid"):
            sel = chosen if meth == "greedy" else m.solve(meth, size=n, seed=seed).solution.chosen
            lin, missing, _ = m.worst_case(sel)
            res = m.monte_carlo_check(sel, runs=max(100, runs // 3), missing=1)  # the most crucial k-subset missing
            acc.setdefault((meth, k), []).append((lin + 0.05, res[0]["mc_max_trace"], res[0]["deviation_q99"]))
    rows = []
    for (meth, k), vals in sorted(acc.items(), key=lambda kv: (kv[0][1], kv[0][0] != "greedy", kv[0][0])):
        v = np.array(vals)
        rows.append([k, meth, len(vals), f"{v[:, 0].mean():.4f}", f"{v[:, 1].mean():.4f}", f"{v[:, 2].mean():.3f}",
                     sum(v[:, 0] <= 0.05 + 1e-9)])
    return rows


def orlib(per_class, classes):
    d = shared_instances_dir()
    if d is None:
        return None
    rows = []
    for cls in classes:
        for i in range(1, per_class + 1):
            name = f"scp{cls.lower()}{i}"
            path = d / "setcover" / f"{name}.txt"
            if not path.exists() or i > len(OPTIMA[cls]):
                continue
            p = F.SetCoverPlacement.from_orlib(path)
            t0 = time.perf_counter()
            g = solve(p, "greedy")
            tg = time.perf_counter() - t0
            t0 = time.perf_counter()
            ls = solve(p, "local-search", iterations=20, seed=0)
            tl = time.perf_counter() - t0
            t0 = time.perf_counter()
            r = solve(p, "highs", threads=1)
            tm = time.perf_counter() - t0
            opt = OPTIMA[cls][i - 1]
            rows.append([f"{cls}.{i}", f"{p.num_demand_points}×{p.num_candidates}", opt, int(r.objective),
                         "yes" if r.status is Status.OPTIMAL and r.objective == opt else "NO", f"{tm:.2f}",
                         int(g.objective), f"{100 * (g.objective - opt) / opt:.1f}%", int(ls.objective),
                         f"{100 * (ls.objective - opt) / opt:.1f}%", f"{tg:.3f}", f"{tm / tg:.0f}×"])
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small run (3 trajectories, k <= 1, 200 MC runs)")
    ap.add_argument("--full", action="store_true",
                    help="larger run: 2 OR-Library instances per class, 3 worst hidden subsets per scene")
    args = ap.parse_args(argv)
    quick = args.quick
    seeds = range(3) if quick else range(10)
    runs = 200 if quick else 1000
    label = "quick" if quick else ("full" if args.full else "default")
    out = [f"# Landmark placement benchmark ({label} run: `bench_placement.py{' --' + label if label != 'default' else ''}`)", "",
           f"Machine: {platform.machine()}, Python {platform.python_version()}, {os.cpu_count()} cores shared; "
           f"single-threaded numpy recursion.", ""]

    t_all = time.perf_counter()
    rows, rsets, avg = random_trajectories(seeds, (0, 1))
    out += ["## Robust placement on random 15 m × 15 m trajectories (lazy vs plain greedy)", "",
            "Anchor: the plain greedy of Algorithm 1 in the same run; the paper's 28 min 27 s per set for scale.",
            "", table(["seed", "k", "size (lazy)", "size (plain)", "s lazy", "s plain", "evals lazy", "evals plain",
                       "plain/lazy evals", "paper s / lazy s"], rows), "",
            f"Average sizes: k = 0: {avg[0]:.1f} (paper 5.7), k = 1: {avg[1]:.1f} (paper 9.3).", ""]
    print("\n".join(out[-7:]))

    ks = (0, 1) if quick else (0, 1, 2)
    srows, ssets = paper_scenes(ks)
    out += ["## Sizes on the paper's scenes (built to its description)", "",
            table(["scene", "k", "candidates", "T", "size", "paper", "worst linearised trace", "s"], srows), ""]
    print(out[-2])

    worst = 3 if args.full else 2
    mrows = monte_carlo_rows(ssets, runs, worst)
    out += [f"## Monte-Carlo check ({runs} EKF runs per hidden subset, the {worst} worst subsets by linearised trace)",
            "", "Paper: all traces below 0.05, maximum 0.0439 (surveillance, k = 0).", "",
            table(["scene", "k", "size", "subsets simulated", "max linearised trace", "max MC trace",
                   "q99 max deviation (m)", "all MC traces ≤ ε", "s"], mrows), ""]
    print(out[-2])

    brows = baselines(rsets, runs)
    out += ["## Greedy vs random vs grid, same size (random trajectories; k = 1: most crucial landmark hidden)", "",
            f"Monte-Carlo with {max(100, runs // 3)} EKF runs per set.", "",
            table(["k", "method", "trajectories", "mean worst linearised trace", "mean MC max trace",
                   "mean q99 max deviation (m)", "sets meeting ε"], brows), ""]
    print(out[-2])

    classes = ["4", "E"] if quick else ["4", "5", "6", "A", "B", "C", "D", "E"]
    orows = orlib(2 if args.full else 1, classes)
    if orows is not None:
        out += ["## OR-Library set cover (HiGHS MILP, 1 thread; anchor: the greedy's seconds)", "",
                table(["instance", "rows×cols", "optimum", "MILP", "optimum reached", "MILP s", "greedy",
                       "greedy gap", "local search", "LS gap", "greedy s", "MILP/greedy"], orows), ""]
        print(out[-2])
    out.append(f"Total benchmark time: {time.perf_counter() - t_all:.0f} s.")
    RESULTS.parent.mkdir(parents=True, exist_ok=True)
    RESULTS.write_text("\n".join(out) + "\n")
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
