"""som-wrp before/after the compiled kernels (issue 19 item 6) on the watchman instances of
``bench_watchman.py`` (potholes at d = inf, 5, 3, 2 m; hall-0 at inf, 3 m), both coverage rules.

Each (instance, rule) is timed in worker processes (``--worker``), the old tree (commit ``BEFORE``, the
numpy path, extracted with ``git archive``) and the new one alternately.  A worker first runs the SOM on a
copy of the instance with ``max_epochs=3`` (numba compiles or loads its disk cache there, and the
imports are warm; the SOM alone), then on a fresh problem: ``solve(p, "som-wrp", seed=0)`` — the *first run*, with
the mesh, cover set, T_init (oracle, probe relation) and the verification — then seeds 1, 2 and 0
again on the same problem (*warm runs*: the problem's caches built).  CPU seconds
(``time.process_time``, one thread; the fork guard is off, ``NAVOPT_WALL_CLOCK_GUARD=0``), the same
``time_limit`` as ``bench_watchman.py`` (900 s, never reached).  ``same routes``: the route lengths
of every seed are equal before and after, to the last bit.

Usage: ``python benchmarks/bench_som_wrp_speed.py [--rows potholes:3,hall-0:inf]``; writes the section
"som-wrp on the kernels" of ``benchmarks/results/som.md`` (the other sections are kept).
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

ROOT = Path(__file__).resolve().parent.parent
TREE = Path(os.environ.get("NAVOPT_BENCH_TREE", str(ROOT)))
sys.path.insert(0, str(TREE))
os.environ["NAVOPT_WALL_CLOCK_GUARD"] = "0"
#: the commit before som-wrp's kernels (and before the shared goal-vertex visibility)
BEFORE = "8ece21d"
RESULTS = ROOT / "benchmarks" / "results" / "som.md"
TITLE = "## som-wrp on the kernels"
ROWS = [("potholes", "inf"), ("potholes", "5"), ("potholes", "3"), ("potholes", "2"), ("hall-0", "inf"),
        ("hall-0", "3")]
COVERAGES = ("cover-set", "reach")
SEEDS = (1, 2, 0)
TIME_LIMIT = 900.0
#: context only: A2 Table 4's proposed-SOM times on its own maps (digest_003.md §3)
A2_NOTE = (" For scale only (other maps, so no comparison at equal size): A2 Table 4's proposed SOM (C++, 2.6 GHz "
           "Athlon) took T = 1.29 / 1.38 / 10.22 s at d = 3 m and 6.44 / 9.90 / 56.10 s at d = 2 m on its maps "
           "jh / ta / pb.")


def instance(name: str, d: str):
    from formulations.geometry.polygon_map import PolygonMap
    from formulations.watchman import WatchmanRoute, random_hall
    from instances import shared_instances_dir

    m = random_hall(0) if name == "hall-0" else PolygonMap.read(shared_instances_dir() / "polygon_maps" / "potholes.txt")
    return WatchmanRoute(m, float(d))


def worker(name: str, d: str, coverage: str) -> dict:
    import formulations.watchman.methods as methods
    from solvers import solve

    som_cpu = []
    inner = methods.wrp_som

    def timed_som(*a, **kw):  # the SOM's own share of the call (the method patches and verifies after it)
        t0 = time.process_time()
        try:
            return inner(*a, **kw)
        finally:
            som_cpu.append(time.process_time() - t0)

    methods.wrp_som = timed_som
    # warm-up on a copy, the SOM alone (a 3-epoch ring's patched route can fail verify(), e.g. potholes
    # d = 2 `reach` before and after the kernels: a patch shortfall reported separately)
    inner(instance(name, d), seed=0, coverage=coverage, max_epochs=3, patch=False)
    p = instance(name, d)
    runs = []
    for seed in (0, *SEEDS):
        t0 = time.process_time()
        r = solve(p, "som-wrp", seed=seed, coverage=coverage, time_limit=TIME_LIMIT)
        runs.append((seed, time.process_time() - t0, som_cpu[-1], repr(float(r.objective)),
                     bool(r.verdict and r.verdict.feasible)))
    return {"first": runs[0][1], "runs": runs[1:]}


def row(name, d, coverage, got) -> str:
    fb, fa = (min(w["first"] for w in got[k]) for k in ("before", "after"))
    wb, wa = (min(r[1] for w in got[k] for r in w["runs"]) for k in ("before", "after"))
    sb, sa = (min(r[2] for w in got[k] for r in w["runs"]) for k in ("before", "after"))
    lb = {(r[0], r[3]) for w in got["before"] for r in w["runs"]}
    la = {(r[0], r[3]) for w in got["after"] for r in w["runs"]}
    ok = all(r[4] for k in got for w in got[k] for r in w["runs"])
    n = sum(len(w["runs"]) for w in got["after"])
    return (f"| {name} | {d} | {coverage} | {fb:.2f} / {fa:.2f} | {wb:.2f} / {wa:.2f} | {sb:.3f} / {sa:.3f} | "
            f"×{sb / sa:.1f} | {'yes' if lb == la else 'NO'} | {'yes' if ok else 'NO'} | {n} |")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rows", help="comma-separated map:d rows (default: the six of bench_watchman.py)")
    ap.add_argument("--rounds", type=int, default=1, help="before/after worker pairs per row")
    ap.add_argument("--worker", nargs=3, metavar=("MAP", "D", "COVERAGE"), help="internal: time one row here")
    args = ap.parse_args(argv)
    if args.worker:
        print(json.dumps(worker(*args.worker)))
        return
    rows = [tuple(x.split(":")) for x in args.rows.split(",")] if args.rows else ROWS
    before = Path(tempfile.mkdtemp(prefix="navopt-wrp-before-"))
    arch = subprocess.run(["git", "archive", BEFORE, "formulations", "solvers", "instances"], cwd=ROOT,
                          capture_output=True, check=True).stdout
    subprocess.run(["tar", "-x", "-C", str(before)], input=arch, check=True)
    load0, t0 = os.getloadavg(), time.perf_counter()
    date = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    lines = ["| map | d (m) | coverage | first run before / after [s] | warm run before / after [s] "
             "| warm SOM before / after [s] | SOM speed-up | same routes | verified | warm runs after |",
             "|" + "---|" * 10]
    for name, d in rows:
        for coverage in COVERAGES:
            got = {"before": [], "after": []}
            for _ in range(args.rounds):
                for which, tree in (("before", before), ("after", ROOT)):
                    env = dict(os.environ, NAVOPT_BENCH_TREE=str(tree), OPENBLAS_NUM_THREADS="1")
                    out = subprocess.run([sys.executable, __file__, "--worker", name, d, coverage], env=env,
                                         capture_output=True, text=True, check=True).stdout
                    got[which].append(json.loads(out.strip().splitlines()[-1]))
            lines.append(row(name, d, coverage, got))
            print(lines[-1], flush=True)
    load1 = os.getloadavg()
    text = [TITLE, "",
            f"`bench_som_wrp_speed.py` on {date}, {time.perf_counter() - t0:.0f} s, load average {load0[0]:.2f} "
            f"at the start and {load1[0]:.2f} at the end (`uptime`; 2 cores shared with other jobs; timings at nice "
            f"0).  `som-wrp` before (commit {BEFORE}: the numpy path, plain `ApproximatePaths`, shapely coverage "
            "tests) and after the compiled kernels (`formulations.som.wrp_kernels`: the ring on `FastPaths`' "
            "kernels, ring-segment cells by a certified compiled test, uncertain segments on the Python path), "
            f"in separate worker processes, {args.rounds} before/after pair(s) per row, on the instances of "
            "`bench_watchman.py`.  *First run* = `solve(p, \"som-wrp\", seed=0)` on a fresh problem (mesh, cover "
            "set, T_init, the SOM, the patch and the verification); *warm run* = the minimum over seeds 1, 2, 0 "
            "on the same problem afterwards (its mesh, cover set, oracle and probe relation cached, as in the "
            "20-run protocol of `bench_watchman.py`); *warm SOM* = the SOM's own share of a warm run (the call "
            "of `wrp_som` inside the method; the rest is the method's coverage patch and `verify()`, not SOM "
            "code).  CPU seconds (one thread), minima; numba's "
            "compilation is excluded (each worker first runs the SOM on a copy of the instance for 3 epochs).  `same "
            "routes`: the route length of each seed equal before and after, bit for bit; the golden test "
            "`tests/formulations/test_som_wrp_kernels.py` checks 10 recorded routes point for point." + A2_NOTE, "",
            *lines, ""]
    write_section(text)
    print("\n".join(text))


def write_section(text: list[str]) -> None:
    """Replace (or add, after the SOM speed section) this section of som.md."""
    old = RESULTS.read_text().splitlines() if RESULTS.exists() else []
    starts = [i for i, s in enumerate(old) if s.startswith("## ")]
    if TITLE in old:
        i = old.index(TITLE)
        j = next((k for k in starts if k > i), len(old))
        new = old[:i] + text + old[j:]
    else:
        speed = next((i for i in starts if old[i].startswith("## SOM speed")), None)
        j = next((k for k in starts if speed is not None and k > speed), len(old))
        new = old[:j] + text + old[j:]
    RESULTS.write_text("\n".join(new).rstrip() + "\n")


if __name__ == "__main__":
    main()
