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

``--stage CSV`` runs (or resumes) A9's and A10's protocols on the thesis's own maps, the Stage bitmaps
*cave* and *autolab* (:mod:`formulations.exploration.campaign`), appending one row per run to ``CSV``;
``--until HH:MM`` (UTC) hands out no new run after that time.  Their tables (A9 Tables II/III and A10
Tables I/II beside ours, with confidence intervals and verdicts) then head the results file, and the
sections of the earlier run on today's maps stay below them as extra rows.

Usage: ``python benchmarks/bench_exploration.py [--quick] [--workers 2]``;
``python benchmarks/bench_exploration.py --stage benchmarks/results/exploration_campaign.csv --until 04:10``
(that file holds the rows of the 2026-12-24 campaign: resume it there to complete the protocol)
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
from formulations.exploration.campaign import (a9_claims, a9_pooled_table, a9_stage_table, a10_claims,  # noqa: E402
                                               a10_stage_table, protocol_jobs, read_campaign, run_campaign)
from formulations.exploration.smax_study import a10_smax_claims, a10_smax_jobs, a10_smax_table  # noqa: E402
from instances import shared_instances_dir  # noqa: E402
from instances.grid_maps import office_map, read_moving_ai_map  # noqa: E402


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small run (a few runs per configuration)")
    ap.add_argument("--workers", type=int, default=2, help="worker processes for the runs")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "exploration.md"))
    ap.add_argument("--stage", metavar="CSV", help="run/resume A9 and A10 on the Stage maps, rows appended to CSV")
    ap.add_argument("--until", metavar="HH:MM", help="with --stage: start no run after this UTC time")
    ap.add_argument("--tables-only", action="store_true", help="with --stage: only write the tables of the CSV")
    args = ap.parse_args(argv)
    quick = args.quick
    inst = shared_instances_dir()
    if inst is None:
        print("public instances not found (../shared/instances): nothing to measure")
        return 0
    if args.stage:
        return stage_campaign(args, inst)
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


EXTRA_MARK = "## Extra rows: today's maps (the earlier full run)"


def stage_campaign(args, inst) -> int:
    """A9/A10 on cave and autolab: run what fits, then write the tables above the earlier sections."""
    import datetime as dt

    folder = inst / "stage_maps"
    if not (folder / "cave.png").exists():
        print(f"Stage maps not found in {folder}: nothing to measure")
        return 0
    a9_runs, a10_runs = (2, 1) if args.quick else (30, 20)
    if not args.tables_only:
        deadline = None
        if args.until:
            now = dt.datetime.now(dt.timezone.utc)
            hh, mm = (int(v) for v in args.until.split(":"))
            deadline = now.replace(hour=hh, minute=mm, second=0, microsecond=0).timestamp()
        jobs = protocol_jobs(a9_runs, a10_runs)
        if not args.quick:  # A10's s_max study after the main comparison (its s_max = 7 jobs are the same)
            jobs += a10_smax_jobs(runs=a10_runs)
        done = run_campaign(jobs, args.stage, folder, workers=args.workers, deadline=deadline)
        print(f"{done} runs done now")
    df = read_campaign(args.stage)
    a9 = df[df.study == "a9"]
    a10 = df[df.study == "a10"]
    short = len(a9) + len(a10[a10.smax == 7]) < len(protocol_jobs(a9_runs, a10_runs))  # the main protocol's runs
    out = [f"# Exploration benchmark ({'quick' if args.quick else 'full'} protocol{', cut to what fitted' if short else ''})", "",
           f"Written {dt.datetime.now(dt.timezone.utc):%Y-%m-%d %H:%M} UTC; load average while the runs ran "
           f"{df.load1.min():.1f}–{df.load1.max():.1f} (2 cores shared by several agents; runs at `nice -n 15`); "
           f"{len(df)} runs, {df.wall_s.sum() / 3600:.1f} h of run wall time. Rows: `{Path(args.stage).name}` "
           "(one per run, appended as each finished).", "",
           "## A9 on the thesis's maps: TSP distance cost vs greedy (one robot)", "",
           "Maps: the Stage bitmaps *cave* (25 × 20 m) and *autolab* (35 × 35 m) at A9's scales "
           "(`instances.stage_maps`), 0.25 m cells (the thesis: 0.1 m), obstacle where any pixel of a cell is "
           "black; A9 Table I's five start poses with x right, y up from the bottom-left corner (y down puts "
           "cave's [16, 8] in an obstacle), orientation 0°. Sensor: **180° field of view** (A9's SICK LMS200), "
           "range ρ = 2, 3, 5 m, beams that stop at and see the first obstacle, sensing at every 45° while the "
           "robot turns in place. Goal selection every **1 s of simulated time** = 2 cells at 0.4 m/s (the "
           "speed A9's run times imply: ~100 m in 4 min on cave 5 m, ~330 m in 15 min on autolab 2 m). "
           "A9's representative rule `1 + |Q|/(2D)`. Run k of a configuration starts from the pose moved to a "
           "cell drawn uniformly within 1 m (seeded by k and the pose; the same for both methods), since our "
           "simulator is deterministic for a start where Stage's runs differ by simulation noise. "
           "Differs from A9 in: a grid simulator (one cell per step, no VFH+, no dynamics), 0.25 m cells, the "
           "start jitter, and the number of runs shown per row. Ratio ours = the mean of the paired per-run "
           "ratios TSP / greedy · 100 % with its 95 % t-interval (A9's Ratio is avg_TSP / avg_greedy; the two "
           "agree when the spread is small); means ± 95 % t-intervals, (sd) the standard deviation; 'TSP "
           "shorter' means the ratio's interval lies below 100 %.",
           "", "Headline: the five poses pooled per map and range (A9 ran 5 × 30 = 150 pairs each).", "",
           a9_pooled_table(df), "", "Per pose, beside A9 Tables II (cave) and III (autolab):", "",
           a9_stage_table(df), "", "Claims (digest §10):", "", a9_claims(df), "",
           "## A10 on autolab: goal assignment for teams (longest travelled distance L)", "",
           "A10's map *jh* (a 21 × 24 m administrative building) is **not published**; autolab (35 × 35 m) "
           "stands in, so no row can reproduce A10's numbers. Team starts: m distinct cells drawn within 1 m of "
           "autolab's pose 1 [12, 18] (widened when too few), one perturbation per run. Sensor 270° (A10's "
           "HOKUYO), s_max = 7 steps (of 0.25 m cells, 1.75 m; A10's 7 steps were 0.05 m cells, 0.35 m), A10's "
           "representative rule `1 + ⌊f/(1.8D) + 0.5⌋`. A10 ran 20 perturbations with 1 trial for iterative "
           "and Hungarian and 20 trials for greedy and MTSP (10,080 trials); here each strategy runs once per "
           "perturbation. Marks: paired two-sided Wilcoxon signed-rank test at A10's p < 0.001 ('+' the first "
           "shorter, '−' longer, '=' not different); the thesis's Table II marks in brackets.", "",
           a10_stage_table(df), "", "Claims (digest §11):", "", a10_claims(df), "",
           "### A10's planning-period study (m = 7, ρ = 3 m; A10 §IV-A.1, Fig. 3)", "",
           "s_max = the navigation steps executed between two assignments (`replanning_period`), in our 0.25 m "
           "cells; A10's Fig. 3 has 17 values on jh (14,280 trials; the values and numbers are only in the "
           "figure, so no number of the thesis stands beside ours). Same perturbed starts as the main "
           "comparison (run k of every s_max starts alike; s_max = 7 is the main comparison's rows); each "
           "strategy once per perturbation. Decision seconds = wall time of all assignments of a run "
           "(Python, this machine; A10: C++ on a 3.2 GHz workstation); `load` = the mean 1-min load average "
           "while that row's runs ran (the s_max = 7 rows ran with the main comparison, under heavier load).", "",
           a10_smax_table(df), "", "Claims (A10 §IV-A.1):", "", a10_smax_claims(df), "",
           f"A9 rows: {len(a9)} runs; A10 rows: {len(a10)} runs.", ""]
    res = Path(args.out)
    old = res.read_text() if res.exists() else ""
    if EXTRA_MARK in old:
        tail = old[old.index(EXTRA_MARK):]
    else:
        body = (old.split("\n", 1)[1] if "\n" in old else "").replace("\n## ", "\n### ")
        tail = (EXTRA_MARK + "\n\n*From an earlier full run on today's maps, with the previous sensor model "
                "(360°, a wall cell seen only over a clear line of sight, replanning every 2 steps); kept as extra "
                "rows, not re-run.*\n" + body)
    text = "\n".join(out) + "\n" + tail
    print("\n".join(out))
    res.write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
