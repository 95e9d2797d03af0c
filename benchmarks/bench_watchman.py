"""Watchman routes with a restricted visibility range (A2's d-WRP, issue 7 item 5).

For each map and range ``d``: the anchor ``L_ref`` is the ``"decoupled"`` route (A2's reference:
Kazazakis–Argyros sensing locations for ``d``, then the exact TSP through them by ``highs-bc``; its
TSP status and gap are shown), measured in the same run, and the same with set-cover-reduced
locations; a proven lower bound (:meth:`WatchmanRoute.lower_bound`) gives every route a gap; then ``"som-wrp"`` over several seeds (A2's
``PDM = (mean − L_ref)/L_ref·100``, ``PDB`` for the best run, ``s_L`` = standard deviation of the
lengths in percent of their mean; negative = shorter than the reference) with its default coverage
rule ``"reach"``, one run with A2's own rule ``coverage="cover-set"`` and one with
``coverage="visibility"``, and ``"cover-tspn"``.
Every route is verified by :meth:`WatchmanRoute.verify` (full coverage measured with shapely);
the "verified" column counts the routes that passed.  Beside it, A2 Table 4's numbers for its
maps jh/ta/pb at the same ``d`` (proposed SOM: PDM / PDB) — our maps differ (potholes is an
artificial map with 23 obstacles, not one of Table 4's buildings), so only the trend compares.

Usage: ``python benchmarks/bench_watchman.py [--quick]``; writes ``benchmarks/results/watchman.md``.
"""

from __future__ import annotations

import argparse
import math
import time
from pathlib import Path

import numpy as np

from formulations.geometry.polygon_map import PolygonMap
from formulations.watchman import WatchmanRoute
from instances import shared_instances_dir

RESULTS = Path(__file__).resolve().parent / "results" / "watchman.md"

#: A2 Table 4, proposed SOM (PDM, PDB) per map and d (digest_003.md §3)
TABLE4 = {
    "jh": {math.inf: (-45.29, -49.58), 10.0: (-46.97, -49.65), 5.0: (-43.23, -48.33), 4.0: (-33.73, -38.65),
           3.0: (-17.75, -21.95), 2.0: (-7.54, -12.20), 1.5: (-1.75, -5.40), 1.0: (2.33, -0.74)},
    "ta": {math.inf: (-33.27, -34.59), 10.0: (-32.03, -33.01), 5.0: (-14.86, -17.96), 4.0: (-9.81, -13.82),
           3.0: (-4.78, -9.08), 2.0: (0.29, -3.31), 1.5: (-1.64, -4.40), 1.0: (-0.13, -1.47)},
    "pb": {math.inf: (-20.51, -22.49), 10.0: (-14.63, -16.69), 5.0: (-7.66, -9.31), 4.0: (-6.82, -7.87),
           3.0: (-6.27, -7.02), 2.0: (-5.40, -6.47), 1.5: (-3.25, -4.06), 1.0: (-1.40, -2.05)},
}


def generated_map(seed: int = 0) -> PolygonMap:
    """A 16 m × 12 m hall with six rectangular obstacles placed at random (seeded, non-overlapping)."""
    rng = np.random.default_rng(seed)
    boxes = []
    while len(boxes) < 6:
        w, h = rng.uniform(1.0, 3.0, 2)
        x, y = rng.uniform(1.0, 15.0 - w), rng.uniform(1.0, 11.0 - h)
        if all(x + w + 0.8 < a or a + c + 0.8 < x or y + h + 0.8 < b or b + e + 0.8 < y for a, b, c, e in boxes):
            boxes.append((x, y, w, h))
    holes = [[(x, y), (x + w, y), (x + w, y + h), (x, y + h)] for x, y, w, h in boxes]
    return PolygonMap.rectangle(16, 12, holes=holes, name=f"hall-{seed}")


def timed(p, method, **kw):
    t0 = time.perf_counter()
    r = p.solve(method, **kw)
    return r, time.perf_counter() - t0


def pd(length, ref):
    return 100.0 * (length - ref) / ref


def fmt_d(d):
    return "inf" if not math.isfinite(d) else f"{d:g}"


def run(maps, seeds, time_limit) -> str:
    head = ("| map | d (m) | L_ref (m) | TSP n / status / gap | T_ref (s) | set-cover ref PD % (n) "
            "| som-wrp runs verified | PDM % | PDB % "
            "| s_L % | ring PDM % | T (s) | A2 rule (cover-set) PD % | ring PD % | T (s) "
            "| som-wrp vis PD % | T (s) | cover-tspn PD % | T (s) "
            "| lower bound (m) | best route gap to bound % | A2 T4 PDM/PDB jh | ta | pb |")
    rows = [head, "|" + "|".join(["---"] * (head.count("|") - 1)) + "|"]
    for name, m, ranges in maps:
        for d in ranges:
            p = WatchmanRoute(m, d)
            ref, t_ref = timed(p, "decoupled", time_limit=time_limit)
            L_ref = ref.objective
            tsp = ref.raw
            n_goals = len(ref.solution.nodes) if ref.solution.nodes is not None else 0
            tsp_txt = (f"{n_goals} / {tsp.status.name} / {100 * tsp.gap:.2g} %" if tsp is not None and tsp.gap is not None
                       else f"{n_goals} / - / -")
            sc, _ = timed(p, "decoupled", time_limit=time_limit, placement="set-cover")
            n_sc = len(sc.solution.nodes) if sc.solution.nodes is not None else 0
            lb = p.lower_bound(12, time_limit=60)
            lengths, rings, times, ok = [], [], [], 0
            for s in seeds:
                r, t = timed(p, "som-wrp", seed=s, time_limit=time_limit)
                ok += int(bool(r.verdict and r.verdict.feasible))
                lengths.append(r.objective)
                rings.append(r.raw["ring_length"])
                times.append(t)
            a2, t_a2 = timed(p, "som-wrp", seed=seeds[0], time_limit=time_limit, coverage="cover-set")
            ok_a2 = bool(a2.verdict and a2.verdict.feasible)
            vis, t_vis = timed(p, "som-wrp", seed=seeds[0], time_limit=time_limit, coverage="visibility")
            ok_vis = bool(vis.verdict and vis.verdict.feasible)
            L = np.array(lengths)
            cov, t_cov = timed(p, "cover-tspn", seed=seeds[0], time_limit=time_limit)
            ok_cov = bool(cov.verdict and cov.verdict.feasible)
            t4 = " | ".join(f"{TABLE4[k][d][0]:.1f} / {TABLE4[k][d][1]:.1f}" if d in TABLE4[k] else "-"
                            for k in ("jh", "ta", "pb"))
            s_l = 100.0 * L.std(ddof=1) / L.mean() if len(L) > 1 else 0.0
            best = min([L_ref, sc.objective, cov.objective, vis.objective, a2.objective, *lengths])
            gap_lb = 100.0 * (best - lb.value) / best
            rows.append(f"| {name} | {fmt_d(d)} | {L_ref:.2f} | {tsp_txt} | {t_ref:.1f} "
                        f"| {pd(sc.objective, L_ref):+.2f} ({n_sc}) | {ok}/{len(seeds)} "
                        f"| {pd(L.mean(), L_ref):+.2f} | {pd(L.min(), L_ref):+.2f} | {s_l:.2f} "
                        f"| {pd(np.mean(rings), L_ref):+.2f} | {np.mean(times):.1f} "
                        f"| {pd(a2.objective, L_ref):+.2f}{'' if ok_a2 else ' (not verified)'} "
                        f"| {pd(a2.raw['ring_length'], L_ref):+.2f} | {t_a2:.1f} "
                        f"| {pd(vis.objective, L_ref):+.2f}{'' if ok_vis else ' (not verified)'} | {t_vis:.1f} "
                        f"| {pd(cov.objective, L_ref):+.2f}{'' if ok_cov else ' (not verified)'} | {t_cov:.1f} "
                        f"| {lb.value:.2f} | {gap_lb:.1f} | {t4} |")
            print(rows[-1], flush=True)
    return "\n".join(rows)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="small run: fewer ranges and seeds")
    args = ap.parse_args()
    maps = []
    inst = shared_instances_dir()
    full_ranges = [math.inf, 3.0] if args.quick else [math.inf, 5.0, 3.0, 2.0]
    if inst is not None and (inst / "polygon_maps" / "potholes.txt").exists():
        maps.append(("potholes", PolygonMap.read(inst / "polygon_maps" / "potholes.txt"), full_ranges))
    maps.append(("hall-0", generated_map(0), [math.inf, 3.0]))
    seeds = [1, 2] if args.quick else [1, 2, 3]
    t0 = time.perf_counter()
    table = run(maps, seeds, time_limit=120)
    total = time.perf_counter() - t0
    text = (f"## Watchman routes (d-WRP), {'quick' if args.quick else 'full'} run\n\n"
            f"Anchor `L_ref` = the `decoupled` route (A2's reference: Kazazakis–Argyros sensing locations, one per "
            f"piece of the split convex partition, + exact TSP by `highs-bc`), same run; 'set-cover ref' = the same "
            f"with a greedy set cover of the locations (fewer goals, a stronger reference than A2's). "
            f"'lower bound' = `WatchmanRoute.lower_bound()` (12 witness points: every route must enter the hull of "
            f"each witness's d-visibility region; exact obstacle-free TSPN by `bnb`), a proven bound, so the last "
            f"gap is an upper bound on how far the best route found is from the optimum. "
            f"PDM/PDB/`s_L` over {len(seeds)} seeds of `som-wrp` with its default coverage rule "
            f"`coverage=\"reach\"` (sound: a ring segment through a triangle of a finer probe mesh covers every "
            f"mesh triangle that each point of the probe triangle d-sees whole) (negative = shorter than `L_ref`); "
            f"'ring PDM' = the SOM ring before the coverage-preserving node clean-up; "
            f"'A2 rule (cover-set)' = one run (seed {seeds[0]}) with A2's own coverage rule "
            f"(`coverage=\"cover-set\"`: a segment covers the triangles of the convex cover polygons of "
            f"diameter <= d it passes through), its final and its ring PD; "
            f"'som-wrp vis' = one run (seed {seeds[0]}) with `coverage=\"visibility\"` (our sound extension: a "
            f"polygon also covers the triangles it fully d-sees, not only those inside it). "
            f"A2 Table 4 columns are the thesis's proposed SOM on its maps jh/ta/pb (different maps: "
            f"trend only). Every route verified for full coverage. Total {total:.0f} s.\n\n{table}\n")
    print(text)
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(text)


if __name__ == "__main__":
    main()
