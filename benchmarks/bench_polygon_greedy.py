"""Seed 000 Appendix B: the O(n log n) uniform landmark selection in a simple polygon, timed to n = 10^5.

For random star-shaped simple polygons (``random_star_polygon``, about half the vertices reflex),
``s = 0`` and ``t = n/2``: the seconds of Appendix B's algorithm (two shortest-path trees by the funnel
algorithm, the windows of the useful vertices by binary search, GREEDY) against the anchor measured in the
same run, the general route of §3 (exact window intervals of every vertex along SP(s, t) from the scene's
geometry, ``formulations.geometry.windows.window_intervals`` with the polygon's complement as the
obstacle, then GREEDY) where that finishes within its budget; whether the two optima agree; and the
number of windows where both exist.

Usage: ``python benchmarks/bench_polygon_greedy.py [--quick]``; writes ``benchmarks/results/polygon_greedy.md``.
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
from shapely.geometry import Polygon, box

from formulations import KDisjointPaths
from formulations.geometry.polygon_spt import shortest_path_tree
from formulations.geometry.windows import window_intervals
from formulations.landmark_selection.polygon_vertices import random_star_polygon, vertex_window_intervals

OUT = Path(__file__).resolve().parent / "results" / "polygon_greedy.md"


def general_route(P, w, k):
    """§3's route: exact windows from the geometry, then GREEDY (the anchor)."""
    outer = box(-2, -2, 2, 2).difference(Polygon(P))
    windows = window_intervals(w.path, P, [outer], names=list(range(len(P))))
    return windows, KDisjointPaths.from_windows(windows, k).solve("greedy")


def same_windows(a, b, tol=1e-7) -> bool:
    """The same (landmark, start, end) windows, endpoints within ``tol`` times the path length."""
    ta, tb = sorted(a.tuples()), sorted(b.tuples())
    return len(ta) == len(tb) and all(x[0] == y[0] and abs(x[1] - y[1]) <= tol * a.length
                                      and abs(x[2] - y[2]) <= tol * a.length for x, y in zip(ta, tb))


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--general-budget", type=float, default=120.0, help="largest n-step time for the anchor (s)")
    ap.add_argument("--claims-only", action="store_true", help="rewrite the claims from the rows in the results file")
    args = ap.parse_args(argv)
    if args.claims_only:
        return claims_only()
    sizes = [100, 1000] if args.quick else [100, 1000, 3000, 10000, 30000, 100000]
    k = 3
    rows = []
    general_ok = True
    for n in sizes:
        P = random_star_polygon(n, seed=n)
        t0 = time.perf_counter()
        shortest_path_tree(P, 0)
        t_tree = time.perf_counter() - t0
        t0 = time.perf_counter()
        w = vertex_window_intervals(P, 0, n // 2)
        r = KDisjointPaths.from_windows(w.windows(), k).solve("greedy")
        t_b = time.perf_counter() - t0
        cells = [f"{n:,}", f"{len(w.path_vertices)}", f"{len(w.landmarks):,}", f"{t_tree:.2f}", f"{t_b:.2f}",
                 f"{r.status.value} {r.objective:g}"]
        if general_ok:
            t0 = time.perf_counter()
            windows, g = general_route(P, w, k)
            t_g = time.perf_counter() - t0
            agree = (g.status == r.status and g.objective == r.objective)
            cells += [f"{t_g:.2f}", f"{g.status.value} {g.objective if g.objective is None else f'{g.objective:g}'}",
                      f"{windows.m:,}", "yes" if same_windows(windows, w.windows()) else "**no**",
                      "yes" if agree else "**no**", f"{t_b / max(t_g, 1e-9):.2f}"]
            general_ok = t_g < args.general_budget / 3  # the next size would exceed the budget
        else:
            cells += ["–", "not run (budget)", "–", "–", "–", "–"]
        rows.append("| " + " | ".join(cells) + " |")
        print(rows[-1], flush=True)
    load = Path("/proc/loadavg").read_text().split()[:3] if Path("/proc/loadavg").exists() else ["?"] * 3
    text = ["# Seed 000 Appendix B: uniform landmark selection with polygon vertices as landmarks", "",
            f"Random star-shaped simple polygons (seed = n), s = 0, t = n/2, k = {k}; seconds on a shared 2-core "
            f"machine (load average at the end {', '.join(load)}: other work ran beside it). Appendix B = two "
            "shortest-path trees (funnel) + windows of the useful vertices + GREEDY; the anchor is §3's route "
            "(exact window intervals from the geometry, then GREEDY), run while it stays within its budget. "
            "'ratio' = Appendix B seconds / anchor seconds.", "",
            "| n | SP(s,t) vertices | useful vertices (windows) | one tree s | Appendix B s | Appendix B optimum | "
            "anchor s | anchor optimum | anchor windows | same windows | same optimum | ratio |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|"] + rows + ["",
            "'same windows': the anchor's window intervals equal Appendix B's (landmark, start, end within "
            "1e-7 of the path length). `tests/formulations/test_polygon_vertices.py` checks Appendix B's windows "
            "against visibility sampled with shapely and refined by bisection (30 polygons, every vertex). Until "
            "2026-12-24 the general exact-window code mis-handled this setting, where the landmarks lie on the "
            "obstacle's boundary and SP(s,t) runs along it and through its reflex vertices (it reported a second "
            "window, or cut a window at a touching vertex: n = 200, seed 201 is a test now); the optima agreed "
            "all the same.", "",
            "The funnel algorithm copies the chains when a funnel splits, so its time grows faster than "
            "n log n on these polygons (from a vertex near the centre most of the boundary is visible and the "
            "chains are long); the linear-time versions share the chains in finger trees."]
    text += ["", claims(rows)]
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(text) + "\n")
    print("\n".join(text))


def claims(rows: list[str]) -> str:
    """Appendix B's claims against the table's rows (the markdown rows above: n, ..., seconds, optima)."""
    cells = [[c.strip() for c in r.strip("|").split("|")] for r in rows]
    n = np.array([float(c[0].replace(",", "")) for c in cells])
    t = np.array([float(c[4]) for c in cells])
    big = n >= 1000
    slope = float(np.polyfit(np.log(n[big]), np.log(t[big]), 1)[0]) if big.sum() >= 2 else float("nan")
    nlogn = float(np.polyfit(np.log(n[big]), np.log(n[big] * np.log(n[big])), 1)[0]) if big.sum() >= 2 else float("nan")
    ran = [c for c in cells if c[9] in ("yes", "**no**")]
    same_w = sum(c[9] == "yes" for c in ran)
    same_o = sum(c[10] == "yes" for c in ran)
    verdict_t = ("holds (analogue: our polygons and machine)" if slope <= nlogn + 0.15 else
                 f"not reproduced: our time grows as n^{slope:.2f} (n log n: n^{nlogn:.2f} over the same sizes)")
    return "\n".join([
        "## Appendix B's claims", "",
        "| claim | seed | ours | verdict |", "|---|---|---|---|",
        f"| Theorem B.5: GREEDY with polygon vertices as landmarks in O(n log n) | O(n log n) (no times published) | "
        f"fitted exponent of the Appendix B seconds over n = {int(n[big].min()):,}..{int(n[big].max()):,}: "
        f"{slope:.2f} | {verdict_t} (shared machine: the load varies between rows) |",
        f"| Lemmas B.1–B.4: the windows of the useful vertices are the landmarks' visibility windows on SP(s, t) | "
        f"proved | equal to §3's exact windows on {same_w} of {len(ran)} polygons run | "
        f"{'holds' if same_w == len(ran) and ran else 'does not hold'} on the polygons run |",
        f"| the resulting selection is optimal (GREEDY on the windows, Theorem B.5) | proved | same optimum as §3's "
        f"route + GREEDY on {same_o} of {len(ran)} | {'holds' if same_o == len(ran) and ran else 'does not hold'} |",
    ])


def claims_only() -> None:
    """Rewrite the claims section from the rows already in the results file (no re-run)."""
    text = OUT.read_text()
    body = text.split("\n## Appendix B's claims")[0].rstrip("\n")
    rows = [x for x in body.splitlines() if x.startswith("| ") and x[2:3].isdigit()]
    OUT.write_text(body + "\n\n" + claims(rows) + "\n")
    print(OUT.read_text())


if __name__ == "__main__":
    main()
