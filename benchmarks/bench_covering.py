"""Covering tours (the form :class:`solvers.forms.CoveringTourProblem`): exact ``"highs-cover"`` and the
heuristic ``"cover-local"`` on random Euclidean instances with overlapping groups.

Instances: ``n`` points uniform in a 100 x 100 square, ``max(3, n // 5)`` disk centres uniform in the
square, each group = the points within radius ``150 / sqrt(n)`` (about 7 points) of a centre (the nearest point when
the disk is empty), so groups overlap; with a depot (node 0, the robot's origin) or without.  Sizes
``n = 20, 50, 100, 200`` (the quick run: 20 and 50).

Tables written to ``benchmarks/results/covering.md``:

1. *Overlapping groups*: ``highs-cover`` status, length, proven bound, gap, seconds, root LP rounds,
   edges the LP used; ``cover-local`` length, its gap to the proven optimum (to the bound when
   ``highs-cover`` stops at the limit) and seconds.
2. *Anchors measured in the same run*: (a) the disjoint-group version of every instance (each point
   in the group of its nearest centre, the groups partition the nodes): ``gtsp`` (the project's GTSP
   branch-and-cut, through the reduction :mod:`solvers.reductions.covering_gtsp`) against
   ``highs-cover`` on the same instance, both must agree; (b) brute force (every feasible subset in
   every order) on ``n = 8`` instances against ``highs-cover``.

Every answer is checked by ``violations`` and its length recomputed.  The machine is shared: the load
average (``/proc/loadavg``) is printed beside the timings.
Usage: ``python benchmarks/bench_covering.py [--quick] [--time-limit 120]``.
"""

from __future__ import annotations

import argparse
import itertools
import time
from pathlib import Path

import numpy as np

from solvers import Status, solve
from solvers.forms import CoveringTourProblem
from solvers.reductions import covering_gtsp

RESULTS = Path(__file__).resolve().parent / "results" / "covering.md"


def disk_instance(n: int, seed: int, depot: bool, disjoint: bool = False, radius: float | None = None
                  ) -> CoveringTourProblem:
    """The benchmark instance (disk radius ``150 / sqrt(n)`` unless given: about 7 points per disk);
    ``disjoint``: every point in the group of its nearest centre instead."""
    rng = np.random.default_rng(seed)
    p = rng.random((n, 2)) * 100
    d = np.hypot(*(p[:, None] - p[None]).transpose(2, 0, 1))
    centres = rng.random((max(3, n // 5), 2)) * 100
    dist = np.hypot(*(p[:, None, :] - centres[None]).transpose(2, 0, 1))  # (n, centres)
    if disjoint:
        owner = dist.argmin(axis=1)
        groups = [np.flatnonzero(owner == k) for k in range(centres.shape[0])]
        groups = [g for g in groups if g.size]
    else:
        radius = 150 / np.sqrt(n) if radius is None else radius
        groups = [np.flatnonzero(dist[:, k] <= radius) if (dist[:, k] <= radius).any()
                  else np.array([int(dist[:, k].argmin())]) for k in range(centres.shape[0])]
    return CoveringTourProblem(d, groups, 0 if depot else None)


def brute_force(cp: CoveringTourProblem) -> float:
    best = np.inf
    for size in range(1, cp.n + 1):
        for subset in itertools.combinations(range(cp.n), size):
            if (cp.depot is not None and cp.depot not in subset) or cp.violations(list(subset)):
                continue
            for perm in itertools.permutations(subset[1:]):
                best = min(best, cp.length([subset[0], *perm]))
    return best


def checked(cp, r) -> float:
    assert r.status.has_solution and not cp.violations(r.solution), (r.status, r.message)
    length = cp.length(r.solution)
    assert abs(length - r.objective) <= 1e-6 * max(1.0, length)
    return length


def timed(cp, method, **kw):
    t0 = time.perf_counter()
    r = solve(cp, method, **kw)
    return r, time.perf_counter() - t0


def fmt(v, digits=2) -> str:
    return "-" if v is None else f"{v:.{digits}f}"


def overlapping_table(sizes, time_limit) -> list[str]:
    rows = ["| n | groups | depot | nodes left out | highs-cover status | length | bound | gap % | seconds | "
            "root LP rounds | LP edges / edges | cover-local length | cover-local % over optimum (bound) | "
            "cover-local seconds |",
            "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in sizes:
        for depot in (True, False):
            cp = disk_instance(n, seed=n, depot=depot)
            exact, t_exact = timed(cp, "highs-cover", time_limit=time_limit, seed=0)
            length = checked(cp, exact)
            local, t_local = timed(cp, "cover-local", time_limit=time_limit, seed=0)
            loc = checked(cp, local)
            ref = length if exact.status is Status.OPTIMAL else exact.bound
            over = f"{100 * (loc - ref) / ref:.2f}" if ref else "-"
            if exact.status is not Status.OPTIMAL:
                over += " (bound)"
            assert exact.status is not Status.OPTIMAL or loc >= length - 1e-9, "cover-local beat the optimum"
            gap = exact.gap
            met = exact.metrics
            edges = f"{met.get('edges_used', '-')} / {met.get('edges', n * (n - 1) // 2)}"
            rows.append(f"| {n} | {cp.num_groups} | {'node 0' if depot else 'none'} | "
                        f"{met.get('nodes_left_out', 0)} | {exact.status.name} | "
                        f"{length:.2f} | {fmt(exact.bound)} | {fmt(None if gap is None else 100 * gap)} | "
                        f"{t_exact:.2f} | {met.get('root_rounds', '-')} | {edges} | {loc:.2f} | {over} | "
                        f"{t_local:.2f} |")
            print(rows[-1], flush=True)
    return rows


def anchor_table(sizes, time_limit) -> list[str]:
    rows = ["| instance | n | groups | anchor | anchor length | anchor seconds | highs-cover status | "
            "highs-cover length | highs-cover seconds | time / anchor | agree |",
            "|---|---|---|---|---|---|---|---|---|---|---|"]
    for n in sizes:
        cp = disk_instance(n, seed=n, depot=True, disjoint=True)
        tp, invert = covering_gtsp.apply(cp)
        anchor, t_anchor = timed(tp, "gtsp", time_limit=time_limit, seed=0)
        order = invert(anchor.solution)
        a_len = cp.length(order)
        assert not cp.violations(order)
        exact, t_exact = timed(cp, "highs-cover", time_limit=time_limit, seed=0)
        e_len = checked(cp, exact)
        both = anchor.status is Status.OPTIMAL and exact.status is Status.OPTIMAL
        agree = ("yes" if abs(a_len - e_len) <= 1e-6 * max(1.0, a_len) else "NO") if both else "(not both proved)"
        rows.append(f"| disjoint disks (Voronoi), depot 0 | {n} | {cp.num_groups} | gtsp ({anchor.status.name}) | "
                    f"{a_len:.2f} | {t_anchor:.2f} | {exact.status.name} | {e_len:.2f} | {t_exact:.2f} | "
                    f"{t_exact / max(t_anchor, 1e-9):.2f} | {agree} |")
        print(rows[-1], flush=True)
    for seed in range(3):
        cp = disk_instance(8, seed=seed, depot=seed % 2 == 0, radius=25.0)
        t0 = time.perf_counter()
        best = brute_force(cp)
        t_anchor = time.perf_counter() - t0
        exact, t_exact = timed(cp, "highs-cover", seed=0)
        e_len = checked(cp, exact)
        agree = "yes" if exact.status is Status.OPTIMAL and abs(best - e_len) <= 1e-6 * max(1.0, best) else "NO"
        rows.append(f"| overlapping disks (radius 25), seed {seed}, depot {'0' if seed % 2 == 0 else 'none'} | 8 | "
                    f"{cp.num_groups} | brute force | {best:.2f} | {t_anchor:.2f} | {exact.status.name} | "
                    f"{e_len:.2f} | {t_exact:.2f} | {t_exact / max(t_anchor, 1e-9):.3f} | {agree} |")
        print(rows[-1], flush=True)
    return rows


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="n = 20 and 50 only")
    ap.add_argument("--time-limit", type=float, default=120.0, help="seconds per exact solve")
    args = ap.parse_args()
    sizes = [20, 50] if args.quick else [20, 50, 100, 200]
    t0 = time.perf_counter()
    load_before = Path("/proc/loadavg").read_text().split()[:3]
    over = overlapping_table(sizes, args.time_limit)
    anchors = anchor_table(sizes, args.time_limit)
    load_after = Path("/proc/loadavg").read_text().split()[:3]
    total = time.perf_counter() - t0
    text = "\n".join([
        "# Covering tours: exact `highs-cover` and heuristic `cover-local`",
        "",
        f"Mode: {'quick' if args.quick else 'full'}; machine: 2 shared cores, load average (1, 5, 15 min) "
        f"{' '.join(load_before)} at the start and {' '.join(load_after)} at the end (other engineers' jobs "
        f"ran alongside: timings are wall-clock on a loaded machine); `highs-cover` time limit "
        f"{args.time_limit:g} s.",
        "",
        "Instances: n uniform points in a 100 x 100 square, max(3, n // 5) groups = the points within "
        "150 / sqrt(n) of a random centre (about 7 points each, overlapping); Euclidean distances; the "
        "brute-force instances use radius 25.",
        "",
        "## Overlapping groups",
        "",
        *over,
        "",
        "gap = (length - bound) / length; `cover-local` % over the proven optimum, or over the bound "
        "(marked) where `highs-cover` stopped at the limit.  Nodes left out: nodes of no group through "
        "which the triangle inequality holds (no tour needs them); LP edges / edges: the edge columns the "
        "cut-and-price root used, of all edges between the remaining nodes.",
        "",
        "## Anchors measured in the same run",
        "",
        *anchors,
        "",
        "The disjoint-group instances assign every point to its nearest centre (the groups partition the "
        "nodes, a GTSP): `gtsp` solves the GTSP from `solvers.reductions.covering_gtsp`, exact for "
        "Euclidean distances.  Brute force enumerates every subset with the depot that covers every "
        "group, in every order.",
        "",
        f"Total benchmark time {total:.0f} s.",
        "",
    ])
    RESULTS.write_text(text)
    print(f"wrote {RESULTS}")


if __name__ == "__main__":
    main()
