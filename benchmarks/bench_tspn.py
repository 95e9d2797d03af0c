"""TSP with neighbourhoods benchmark (issue 7, item 8): seconds and gaps of every method.

Four markdown tables, written to ``benchmarks/results/tspn.md``:

* **small**: random disk and box instances (obstacle-free, n = 6..10): every heuristic's gap to the
  exact optimum of ``"bnb"`` (the anchor, measured in the same run) and its time ratio to ``bnb``;
* **cetsp**: Mennell's close-enough TSP files (``../shared/instances/cetsp``): ``"bnb"`` with a time
  limit gives the best proven lower bound; every method's gap is against that bound (an upper bound
  on its true gap) — SOM rules, A4's centroid-TSP + touring reference, sampled GTSP by LKH with and
  without the touring polish;
* **potholes**: convex goals in the thesis's potholes map: the sampled GTSP on geodesic distances
  against the obstacle-free optimum (a proven lower bound);
* **gtsplib**: the GTSPLIB check: ``"gtsp-lkh"`` (Noon–Bean + LKH) against the best-known values of
  ``glns_reference_bks.csv``, and the exact branch-and-cut ``"gtsp"`` under a time limit (its proven
  bound, seeded with the LKH tour).

Gap = (objective − bound) / objective, in percent; every answer is verified by the model.
Usage: ``python benchmarks/bench_tspn.py [--quick] [--large]``.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
from shapely.geometry import box

from formulations.tspn import TSPN, Disk
from solvers import solve

RESULTS = Path(__file__).resolve().parent / "results" / "tspn.md"
SOMS = ["som-interior", "som-attraction", "som-alternate", "som-polygonal"]


def random_disks(seed, n):
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, 10, (n, 2))
    r = rng.uniform(0.3, 1.2, n)
    return TSPN(regions=tuple(Disk(tuple(x), float(y)) for x, y in zip(c, r)), start=(0.0, 0.0))


def random_boxes(seed, n):
    rng = np.random.default_rng(seed)
    c = rng.uniform(0, 10, (n, 2))
    w = rng.uniform(0.2, 1.0, (n, 2))
    return TSPN(regions=tuple(box(x - a, y - b, x + a, y + b) for (x, y), (a, b) in zip(c, w)))


def timed(p, m, **kw):
    t0 = time.perf_counter()
    r = p.solve(m, **kw)
    return r, time.perf_counter() - t0


def pct(obj, bound):
    """Percent gap; rounding noise below 1e-9 shows as 0."""
    g = 100.0 * (obj - bound) / obj
    return 0.0 if abs(g) < 1e-7 else g


def small_table(quick: bool) -> str:
    sizes = [6, 8] if quick else [6, 8, 10]
    seeds = [0] if quick else [0, 1, 2]
    methods = ["touring"] + SOMS + ["gtsp-lkh"]
    rows = {m: [] for m in methods}
    anchor_t = []
    count = 0
    for kind, make in (("disks", random_disks), ("boxes", random_boxes)):
        for n in sizes:
            for seed in seeds:
                p = make(seed, n)
                opt, t_opt = timed(p, "bnb")
                assert opt.status.name == "OPTIMAL"
                anchor_t.append(t_opt)
                count += 1
                for m in methods:
                    opts = {"seed": seed}
                    if m == "gtsp-lkh":
                        opts.update(resolution=0.4, polish=True)
                    r, t = timed(p, m, **opts)
                    assert r.objective >= opt.objective * (1 - 1e-7), (m, r.objective, opt.objective)
                    rows[m].append((pct(r.objective, opt.objective), t, t / t_opt))
                print(f"small {kind} n={n} seed={seed}: bnb {opt.objective:.3f} in {t_opt:.2f} s", file=sys.stderr)
    out = [f"### Small instances: gap to the exact `bnb` optimum ({count} instances: disks and boxes, "
           f"n = {', '.join(map(str, sizes))}, {len(seeds)} seed(s))", "",
           f"Anchor: `bnb`, mean {np.mean(anchor_t):.2f} s per instance (all proven optimal).", "",
           "| method | mean gap % | max gap % | optimal found | mean s | time / bnb |",
           "|---|---|---|---|---|---|"]
    for m in methods:
        g = np.array([x[0] for x in rows[m]])
        out.append(f"| {m} | {g.mean():.2f} | {g.max():.2f} | {int((g < 1e-4).sum())}/{len(g)} | "
                   f"{np.mean([x[1] for x in rows[m]]):.3f} | {np.mean([x[2] for x in rows[m]]):.2f} |")
    return "\n".join(out)


def cetsp_table(quick: bool) -> str:
    from instances.cetsp import read_cetsp
    from instances import shared_instances_dir

    d = shared_instances_dir()
    if d is None:
        return "### CETSP\n\n(skipped: ../shared/instances absent)"
    folder = d / "cetsp" / "cetsp-2d-cities_radius"
    names = ["concentricCircles1", "rotatingDiamonds1"] if quick else \
        ["concentricCircles1", "rotatingDiamonds1", "concentricCircles2"]
    bnb_limit = 10 if quick else 20
    methods = SOMS + ["touring", "gtsp-lkh", "gtsp-lkh+touring"]
    out = ["### Close-enough TSP (Mennell): gap to the best proven bound (`bnb` lower bound)", "",
           f"`bnb` runs {bnb_limit} s; its bound is a proven lower bound, so every gap is an upper bound "
           "on the method's true gap.  SOM rules: best of 3 seeds (mean in brackets).", "",
           "| instance | n | bnb bound | bnb best | " + " | ".join(methods) + " |",
           "|---|---|---|---|" + "---|" * len(methods)]
    for name in names:
        p = read_cetsp(folder / f"{name}.cetsp").tspn()
        b, tb = timed(p, "bnb", time_limit=bnb_limit)
        bound = b.bound
        cells = []
        for m in methods:
            if m in SOMS:
                objs, ts = [], []
                for seed in range(3):
                    r, t = timed(p, m, seed=seed)
                    objs.append(r.objective)
                    ts.append(t)
                cells.append(f"{pct(min(objs), bound):.2f} ({pct(np.mean(objs), bound):.2f}) {np.mean(ts):.2f}s")
            else:
                base = m.split("+")[0]
                opts = {"seed": 1} if base == "gtsp-lkh" else {}
                if base == "gtsp-lkh":
                    opts.update(polish=m.endswith("touring"), resolution=1.5)
                r, t = timed(p, base, **opts)
                cells.append(f"{pct(r.objective, bound):.2f} {t:.2f}s")
        out.append(f"| {name} | {p.n} | {bound:.3f} | {b.objective:.3f} ({b.status.name}, {tb:.0f}s) | "
                   + " | ".join(cells) + " |")
        print(f"cetsp {name}: bound {bound:.3f}", file=sys.stderr)
    return "\n".join(out)


def potholes_table(quick: bool) -> str:
    from formulations.geometry import PolygonMap
    from formulations.tspn import random_regions_in_map
    from instances import shared_instances_dir

    d = shared_instances_dir()
    if d is None:
        return "### Potholes\n\n(skipped: ../shared/instances absent)"
    m = PolygonMap.read(d / "polygon_maps" / "potholes.txt")
    cases = [(5, 0), (8, 0)] if quick else [(5, 0), (8, 0), (8, 1), (12, 0)]
    methods = [("gtsp-lkh", 0.5), ("gtsp-lkh", 0.25), ("gtsp", 0.5)]
    out = ["### Convex goals in the potholes map (A4-style safari problems, obstacles)", "",
           "Lower bound: the exact `bnb` optimum of the same regions without obstacles (geodesic paths "
           "are never shorter).  Methods: the sampled GTSP on exact geodesic distances (visibility "
           "graph), by LKH and by branch-and-cut (20 s limit), at boundary sampling step `res` [m].", "",
           "| n | seed | lower bound | " + " | ".join(f"{a} res {r}" for a, r in methods) + " |",
           "|---|---|---|" + "---|" * len(methods)]
    for n, seed in cases:
        regs = random_regions_in_map(m, n, size=1.5, seed=seed)
        start = tuple(m.random_free_points(1, seed=100 + seed)[0])
        p = TSPN(map=m, regions=regs, start=start)
        lb = TSPN(regions=regs, start=start).solve("bnb", time_limit=30)
        bound = lb.bound
        cells = []
        for meth, res in methods:
            opts = {"resolution": res, "seed": 1}
            if meth == "gtsp":
                opts["time_limit"] = 20
            r, t = timed(p, meth, **opts)
            cells.append(f"{r.objective:.2f} ({pct(r.objective, bound):.1f}%, {t:.1f}s)")
        out.append(f"| {n} | {seed} | {bound:.2f} | " + " | ".join(cells) + " |")
        print(f"potholes n={n} seed={seed}: bound {bound:.2f}", file=sys.stderr)
    return "\n".join(out)


def gtsplib_table(quick: bool, large: bool = False) -> str:
    from instances.gtsplib import gtsplib_best_known, gtsplib_dir, read_gtsplib

    folder = gtsplib_dir()
    if folder is None:
        return "### GTSPLIB\n\n(skipped: ../shared/instances absent)"
    bks = gtsplib_best_known()
    names = ["tiny", "39rat195"] + (["107si535"] if large else [])
    bc_limit = 30 if quick else 90
    out = ["### GTSPLIB: Noon–Bean + LKH against the best-known values; branch-and-cut bound", "",
           f"`gtsp` (branch-and-cut on HiGHS) runs at most {bc_limit} s, seeded with the LKH tour; its "
           "bound is proven.  Anchor: `gtsp-lkh` time.", "",
           "| instance | nodes | clusters | best known | gtsp-lkh | gap to BKS % | s | gtsp status | "
           "gtsp bound | gap % | s | time / lkh |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for name in names:
        inst = read_gtsplib(folder / f"{name}.gtsp")
        tp = inst.tour_problem()
        t0 = time.perf_counter()
        lk = solve(tp, "gtsp-lkh", seed=1, runs=1 if inst.n > 300 else 5)
        t_lk = time.perf_counter() - t0
        t0 = time.perf_counter()
        bc = solve(tp, "gtsp", time_limit=bc_limit, initial_tour=lk.solution)
        t_bc = time.perf_counter() - t0
        best = bks.get(inst.name, bks.get(name))
        best_s = f"{best:.0f}" if best is not None else "–"
        gap_bks = f"{100 * (lk.objective - best) / best:.2f}" if best is not None else "–"
        bound = f"{bc.bound:.1f}" if bc.bound is not None else "–"
        gap = f"{100 * bc.gap:.2f}" if bc.gap is not None else "–"
        out.append(f"| {name} | {inst.n} | {len(inst.clusters)} | {best_s} | {lk.objective:.0f} | {gap_bks} | "
                   f"{t_lk:.1f} | {bc.status.name} | {bound} | {gap} | {t_bc:.1f} | {t_bc / max(t_lk, 1e-9):.1f} |")
        print(f"gtsplib {name}: lkh {lk.objective} bc {bc.status.name} {bc.bound}", file=sys.stderr)
    return "\n".join(out)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small run")
    ap.add_argument("--large", action="store_true", help="add GTSPLIB 107si535 (several minutes)")
    args = ap.parse_args(argv)
    t0 = time.perf_counter()
    parts = [f"## TSP with neighbourhoods ({'quick' if args.quick else 'full'} run)", "",
             small_table(args.quick), "", cetsp_table(args.quick), "", potholes_table(args.quick), "",
             gtsplib_table(args.quick, args.large)]
    parts += ["", f"Total {time.perf_counter() - t0:.0f} s on the shared 2-core machine."]
    text = "\n".join(parts) + "\n"
    print(text)
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(text)


if __name__ == "__main__":
    main()
