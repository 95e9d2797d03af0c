"""Benchmark of the comparison harness: overhead per trivial run, and the speed-up of a sweep.

Table 1 — overhead: median seconds per run of a trivial LP (one variable, HiGHS) when called directly
with ``solve()`` (the anchor), and through ``compare()`` inline (store and verification included), in
one isolated local worker process (pickling, pipes), and on a one-worker Dask ``LocalCluster``.
Each figure is the median over batches of (batch wall time / batch size), after a warm-up batch: the
worker process and the Dask client are started once, as in a long sweep.

Table 2 — speed-up: wall seconds of a sweep of small random MILPs (15 × 30, ~0.03 s each, HiGHS with
one thread) on 1 and 2 local worker processes and on a 2-worker Dask ``LocalCluster`` (cluster start-up
excluded, worker process start-up included); medians of three interleaved repetitions, ratios against
the 1-process sweep measured in the same run.

Usage: ``python benchmarks/bench_compare.py [--quick]``; writes ``benchmarks/results/compare.md``.
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import sys
import time
from pathlib import Path

os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

from solvers import LinearProgram, solve  # noqa: E402
from solvers.compare import Instance, compare  # noqa: E402


def trivial_lp() -> LinearProgram:
    return LinearProgram(c=[1.0], A=[[1.0]], row_lower=[2.0], row_upper=[3.0])


def sweep_instances(count: int) -> list[Instance]:
    from formulations.app.suites import random_milp

    return [Instance(f"milp-{s}", random_milp(15, 30, seed=s, density=0.2)) for s in range(count)]


def per_run(fn, runs: int, batches: int) -> float:
    """Median over batches of (batch wall time / runs), after one warm-up batch (workers started)."""
    fn(2)
    out = []
    for _ in range(batches):
        t0 = time.perf_counter()
        fn(runs)
        out.append((time.perf_counter() - t0) / runs)
    return statistics.median(out)


def overhead_table(quick: bool, cluster) -> list[tuple[str, float]]:
    lp = trivial_lp()
    runs, batches = (20, 3) if quick else (60, 5)

    def direct(n):
        for _ in range(n):
            solve(lp, "highs")

    def through(executor, **kw):
        def go(n):
            compare([Instance(f"t{i}", lp) for i in range(n)], ["highs"], executor=executor, progress=False, **kw)
        return go

    from solvers.compare.workers import DaskExecutor, LocalExecutor

    solve(lp, "highs")  # warm the imports
    local = LocalExecutor(1, keep_alive=True)  # one warm worker, as in a long sweep
    try:
        rows = [("solve() directly (anchor)", per_run(direct, runs, batches)),
                ("compare(), inline", per_run(through("inline"), runs, batches)),
                ("compare(), 1 local worker process", per_run(through(local), runs, batches))]
    finally:
        local.close()
    if cluster is not None:
        rows.append(("compare(), 1-worker Dask LocalCluster",
                     per_run(through(DaskExecutor(cluster[1])), runs, batches)))
    return rows


def speedup_table(quick: bool, cluster2) -> tuple[int, list[tuple[str, float, float]]]:
    """Median over interleaved repetitions (load on shared cores drifts) of each executor's wall time,
    and the summed seconds of the runs inside the workers."""
    count, reps = (40, 1) if quick else (200, 3)
    insts = sweep_instances(count)
    configs = [("1 local process", dict(executor="local", workers=1)),
               ("2 local processes", dict(executor="local", workers=2))]
    if cluster2 is not None:
        configs.append(("2-worker Dask LocalCluster", dict(executor=cluster2)))
    walls: dict[str, list[float]] = {label: [] for label, _ in configs}
    work: dict[str, list[float]] = {label: [] for label, _ in configs}
    for _ in range(reps):
        for label, kw in configs:
            t0 = time.perf_counter()
            df = compare(insts, ["highs"], threads=1, progress=False, **kw)
            walls[label].append(time.perf_counter() - t0)
            work[label].append(float(df.seconds.sum()))
            assert (df.status == "optimal").all(), df.status.value_counts()
    return count, [(label, statistics.median(walls[label]), statistics.median(work[label])) for label, _ in configs]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small run")
    args = ap.parse_args(argv)
    try:
        import distributed
    except ImportError:
        distributed = None
    clusters = None
    if distributed is not None:
        c1 = distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=True, dashboard_address=None,
                                      silence_logs=50)
        c2 = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                      silence_logs=50)
        clusters = (c1, distributed.Client(c1), c2)
    try:
        over = overhead_table(args.quick, clusters)
        count, speed = speedup_table(args.quick, clusters[2] if clusters else None)
    finally:
        if clusters:
            clusters[1].close()
            clusters[0].close()
            clusters[2].close()

    anchor = over[0][1]
    lines = [f"# Comparison harness ({'quick' if args.quick else 'full'} run)", "",
             f"Machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores (shared), "
             f"Python {sys.version.split()[0]}; load average at the end "
             f"{', '.join(f'{x:.1f}' for x in os.getloadavg())} (other work shares these cores: ratios are "
             "indicative).", "",
             "## Overhead per trivial run (1-variable LP, HiGHS)", "",
             "| how | median seconds per run | ratio to solve() |", "|---|---:|---:|"]
    lines += [f"| {label} | {sec:.4f} | {sec / anchor:.1f} |" for label, sec in over]
    base = speed[0][1]
    lines += ["", f"## Sweep of {count} runs (random 15×30 MILPs, HiGHS, 1 thread per run)", "",
              "Median of interleaved repetitions; *run seconds* is the sum of the runs' own times inside the "
              "workers (it grows when the cores are contended).", "",
              "| executor | wall seconds | runs per second | sum of run seconds | speed-up vs 1 process |",
              "|---|---:|---:|---:|---:|"]
    lines += [f"| {label} | {sec:.2f} | {count / sec:.1f} | {work:.2f} | {base / sec:.2f} |"
              for label, sec, work in speed]
    text = "\n".join(lines) + "\n"
    print(text)
    out = Path(__file__).resolve().parent / "results" / "compare.md"
    out.parent.mkdir(parents=True, exist_ok=True)
    out.write_text(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
