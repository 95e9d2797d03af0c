"""Exploration benchmark (issue 8; thesis A9 and A10).

Prints markdown tables and writes them to ``benchmarks/results/exploration.md``:

1. A9: trajectory length and exploration time of ``tsp-cost`` vs ``greedy`` (one robot), paired runs
   from perturbed starts, 95 % confidence intervals, beside the thesis's ratios (72–97 %);
2. A10: the longest travelled distance ``L`` of greedy / iterative / hungarian / mtsp for teams of
   2–10 robots on two buildings (many small rooms; an office of rooms off corridors), beside A10
   Table I;
3. the gap of every assignment heuristic to the exact optimum on snapshots recorded in the team runs
   (subset DP; the HiGHS MILP on the smaller ones), with times;
4. the min-max mTSP benchmark (depot = node 1) against the best-known values;
5. simulated steps per second and milliseconds per goal decision, per strategy and team size.

Anchors measured in the same run: greedy (ratios in 1, 2 and 5), the exact optimum (3), the
best-known value (4).

Usage: ``python benchmarks/bench_exploration.py [--quick] [--workers 2]``
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

import pandas as pd  # noqa: E402

from formulations.exploration.experiments import (a9_sweep, a9_table, a10_sweep, a10_table,  # noqa: E402
                                                  assignment_gaps, gap_table, mtsp_benchmark, mtsp_table,
                                                  performance_table)
from instances import shared_instances_dir  # noqa: E402
from instances.grid_maps import office_map, read_moving_ai_map  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small run (a few runs per configuration)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes for the runs")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "exploration.md"))
    args = ap.parse_args(argv)
    quick = args.quick
    inst = shared_instances_dir()
    if inst is None:
        print("public instances not found (../shared/instances): nothing to measure")
        return 0
    t_all = time.perf_counter()
    # maps of the kinds A9 used: open space (cave, 25 x 20 m) and office-like (autolab, 35 x 35 m)
    cave = read_moving_ai_map(inst / "grid_maps" / "den312d.map", resolution=0.4).cropped()
    office = office_map(4, 3, room_size=10, seed=3, resolution=0.5)
    # A10's jh building (21 x 24 m): the Moving AI room map at 0.7 m cells (22 x 22 m)
    rooms = read_moving_ai_map(inst / "grid_maps" / "room-32-32-4.map", resolution=0.7)
    out = [f"# Exploration benchmark ({'quick' if quick else 'full'} run)", "",
           f"Maps: open = `{cave.name}` at {cave.resolution} m/cell ({cave.size_m[0]:.0f} × {cave.size_m[1]:.0f} m, "
           f"{cave.free_cells} free cells); office = `{office.name}` at {office.resolution} m/cell "
           f"({office.size_m[0]:.0f} × {office.size_m[1]:.0f} m); team map = `{rooms.name}` at "
           f"{rooms.resolution} m/cell ({rooms.size_m[0]:.0f} × {rooms.size_m[1]:.0f} m). "
           "One cell per step, sensing after every cell, 360° range sensor.", ""]

    # 1. A9
    t0 = time.perf_counter()
    if quick:
        df9 = a9_sweep({"office": office}, ranges_m=(3.0,), runs=2, replanning_period=2, workers=args.workers)
    else:
        df9 = a9_sweep({"open": cave, "office": office}, ranges_m=(2.0, 3.0, 5.0), runs=5,
                       replanning_period=2, workers=args.workers)
    out += ["## A9: TSP distance cost vs greedy (one robot)", "",
            "Paired runs (same perturbed start and seed); replanning every 2 steps; A9's representative rule "
            "`1 + |Q|/(2D)`. Ratio = tsp-cost / greedy per pair, mean ± 95 % CI. Thesis: A9 Tables II–III "
            "(trajectory length, 5 poses × 30 runs each).", "", a9_table(df9), "",
            f"({len(df9)} runs, {time.perf_counter() - t0:.0f} s)", ""]

    # 2. A10
    t0 = time.perf_counter()
    sizes = (2, 5) if quick else (2, 3, 5, 7, 10)
    df10 = a10_sweep(rooms, team_sizes=sizes, ranges_m=(3.0,), runs=2 if quick else 6, replanning_period=7,
                     workers=args.workers, record_snapshots=True)
    out += ["## A10: goal assignment for teams (longest travelled distance L)", "",
            "ρ = 3 m, s_max = 7, A10's representative rule `1 + ⌊f/(1.8D) + 0.5⌋`; the four strategies start from "
            "the same perturbed positions; mean ± 95 % CI; mtsp / hungarian is the paired ratio. Thesis: A10 "
            "Table I (map jh, 20 perturbations).", "", a10_table(df10), "",
            f"({len(df10)} runs, {time.perf_counter() - t0:.0f} s)", ""]

    # 2b. A10 on the office building (closer to jh's size and layout: rooms off corridors)
    t0 = time.perf_counter()
    df10o = a10_sweep(office, team_sizes=(3,) if quick else (3, 5, 7, 10), ranges_m=(3.0,),
                      runs=1 if quick else 4, replanning_period=7, workers=args.workers)
    out += [f"### A10 on the office building `{office.name}` ({office.size_m[0]:.0f} × {office.size_m[1]:.0f} m)", "",
            a10_table(df10o), "", f"({len(df10o)} runs, {time.perf_counter() - t0:.0f} s)", ""]

    # 3. gaps on real snapshots
    t0 = time.perf_counter()
    snaps = []
    for row in df10[(df10.strategy == "mtsp") & (df10.run < (1 if quick else 3))].itertuples():
        picked = [s for s in row.snapshots if 3 <= s.goal_cells.shape[0] <= (9 if quick else 11)]
        if picked:
            snaps.append(picked[len(picked) // 2])      # one mid-run decision per run
    gaps = assignment_gaps(snaps, max_goals=11, milp_max_goals=7 if quick else 8)
    out += ["## Assignment heuristics against the exact optimum (min-max, real snapshots)", "",
            "Snapshots recorded during the mtsp team runs above (robots' positions, frontier representatives, "
            "geodesic distances); every heuristic's routes verified; gap = (L − L*) / L* with L* from the exact "
            "subset DP (the HiGHS MILP agrees where run). greedy / iterative / hungarian are repeated round "
            "after round until every goal is assigned; local-search and ortools have 0.5 s.", "",
            gap_table(gaps), "", f"({gaps.snapshot.nunique()} snapshots, {time.perf_counter() - t0:.0f} s)", ""]

    # 4. mTSP benchmark
    t0 = time.perf_counter()
    cases = [("eil51", 10)] if quick else [("eil51", 3), ("eil51", 5), ("eil51", 7), ("eil51", 10),
                                           ("berlin52", 7), ("eil76", 7)]
    mt = mtsp_benchmark(inst, cases, time_limit=2.0 if quick else 4.0)
    out += ["## Min-max mTSP benchmark (depot = node 1, unrounded Euclidean)", "",
            "Best-known values from `known_values.csv` (LKH-3 benchmark); where one equals the lower bound "
            "2·max d(depot, i) it is optimal and must be matched. ortools = routing with a global span cost; "
            "local-search (same time in all) = relocate / or-opt (segments of 1–3 goals), exchange and 2-opt* "
            "between routes with 2-opt / Or-opt inside them, and seeded ruin-and-recreate rounds (iterated local "
            "search) from the iterative rounds and an OR-Tools start of its own; OPTIMAL when it reaches the bound.", "",
            mtsp_table(mt), "", f"({time.perf_counter() - t0:.0f} s)", ""]

    # 5. performance
    perf = pd.concat([df9, df10.drop(columns=["snapshots"]), df10o], ignore_index=True)
    out += ["## Simulation speed and decision time", "", performance_table(perf), "",
            f"Total wall time {time.perf_counter() - t_all:.0f} s with {args.workers} worker(s).", ""]
    text = "\n".join(out)
    print(text)
    Path(args.out).parent.mkdir(parents=True, exist_ok=True)
    Path(args.out).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
