"""Builds notebooks/08_localization.ipynb (run from the repository root, then execute it with
``python notebooks/src/execute.py notebooks/08_localization.ipynb``; NAVOPT_QUICK=1 shrinks it)."""

import nbformat as nbf

cells = []
md = lambda s: cells.append(nbf.v4.new_markdown_cell(s))  # noqa: E731
code = lambda s: cells.append(nbf.v4.new_code_cell(s))  # noqa: E731

md(r"""# 08 — Localizing a robot with minimum travel (seed 002)

Dudek, Romanik & Whitesides: a robot with a compass and a range sensor wakes up somewhere in a known
simple polygon `P`.  It senses `V`; every point of `P` with the same view is a hypothesis (`H`,
`k = |H|`).  It must travel and probe until one hypothesis is left.  A **localizing decision tree**
(Def. 2.2) is the plan, its **weighted height** (Def. 2.3) the worst travel.  Strategy MDL (§5.1)
travels at most `(k-1)·d` (Theorem 5.2), `d` the optimal verification tour (Def. 2.1); MDLR (§5.4)
keeps that bound with at most `k(k-1)` reference points.

`formulations.localization.RobotLocalization` computes `H` (vertex matching checked by recomputed
visibility polygons), the visibility cells and the overlay arrangement of the `k` translates, the
reference points `Q` and `Q'`, and builds trees with `"mdl"`, `"mdlr"`, `"nearest-informative"`,
our `"information-per-metre"` and the exact optimal tree `"exact"` (k ≤ 6).  Every tree goes
through `verify()`, which replays it for every hypothesis with freshly computed views.  The optimal
verification tours are covering tours, solved by our exact DP and by `solvers.solve(form,
"highs-cover")`.  `NAVOPT_QUICK=1` shrinks the instances.""")

code(r"""import os, time
import numpy as np
import matplotlib.pyplot as plt
from formulations.localization import (RobotLocalization, two_rooms, four_rooms, hallway_polygon, office_polygon,
                                       comb_staircase, adt_staircase, adt_height)
from formulations.localization.tours import verification_tour
QUICK = os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")
METHODS = ["mdl", "mdlr", "nearest-informative", "information-per-metre", "exact"]

def run_all(p, methods=METHODS):
    out = {}
    for m in methods:
        t0 = time.perf_counter()
        r = p.solve(m, time_limit=60) if m == "exact" else p.solve(m)
        out[m] = (r, time.perf_counter() - t0)
    k = p.k
    print(f"k = {k}, cells = {len(p.arrangement)}, |Q| = {len(p.reference_points)}, |Q'| = {len(p.reduced_indices)}")
    opt = out["exact"][0].objective if "exact" in out and out["exact"][0].status.has_solution else None
    for m, (r, t) in out.items():
        if not r.status.has_solution:
            print(f"{m:22s} {r.status}: {r.message}"); continue
        mt = r.solution.metrics
        trips = np.array(mt["round_trips"]) if "round_trips" in mt else np.zeros(1)
        d_all = np.array(mt["d_all"]) if "d_all" in mt else np.ones(1)
        worst = float((trips / max(k - 1, 1) / d_all).max()) if k > 1 else 0.0
        rel = "" if opt is None else f"  height/opt {r.objective / opt:5.2f}"
        print(f"{m:22s} height {r.objective:7.3f} m  d = {mt['d']:6.3f} m  worst trip/((k-1)d) {worst:5.3f}{rel}  "
              f"verified {r.verdict.feasible}  {t:5.2f} s")
    return out""")

md(r"""## Fig. 2.1: two identical rooms

Deep inside either room the robot sees the same thing (`k = 2`).  Left: `P`, `V` drawn at each
hypothesis.  Right: the overlay arrangement in the robot frame (the origin is every hypothesis),
cells coloured by the partition of `H` they induce.""")

code(r"""p = two_rooms()
fig, ax = plt.subplots(1, 2, figsize=(13, 4))
p.plot(ax[0]); p.arrangement.plot(ax[1]); fig.tight_layout(); plt.show()
res = run_all(p)""")

code(r"""tree = res["mdl"][0].solution
fig, ax = plt.subplots(1, 3, figsize=(16, 4))
tree.plot(ax[0]); tree.plot_tree(ax[1])
vt = verification_tour(p, p.true_index, "highs-cover")
vt.plot(ax[2], offset=p.position, map=p.map); fig.tight_layout(); plt.show()
print("verification tour: DP", round(verification_tour(p).length, 6), " highs-cover", round(vt.length, 6))""")

md(r"""## Fig. 2.2-style: four identical rooms

Here MDL's round trips to the nearest distinguishing point add up: its tree is several times higher
than the optimal tree (still within Corollary 5.3's `2(k-1)`), while its travel stays within
Theorem 5.2's `(k-1)·d` for every hypothesis.""")

code(r"""p = four_rooms()
res = run_all(p)
fig, ax = plt.subplots(2, 2, figsize=(15, 8))
for row, m in enumerate(["mdl", "exact"]):
    res[m][0].solution.plot(ax[row, 0]); res[m][0].solution.plot_tree(ax[row, 1])
fig.tight_layout(); plt.show()""")

md(r"""## Random orthogonal offices

A hallway with rooms drawn from two templates; repeated rooms whose hallway views agree give
`k >= 2`.""")

code(r"""p = office_polygon(6 if QUICK else 8, seed=1 if QUICK else 0)
fig, ax = plt.subplots(figsize=(14, 4)); p.plot(ax); plt.show()
methods = METHODS if len(p.reference_points) <= 1500 else METHODS[:-1]
res = run_all(p, methods)
fig, ax = plt.subplots(1, 2, figsize=(16, 4))
res["mdlr"][0].solution.plot(ax[0]); res["mdlr"][0].solution.plot_tree(ax[1]); fig.tight_layout(); plt.show()""")

md(r"""## Fig. 4.2: the hallway whose arrangement explodes

`k` unit rooms at the bottom, `k-1` at the top at the paper's spacing; the visibility edges of the
bottom rooms meet at different angles in every translate.  The paper proves Ω(k^5) cells; we count
the cells for small `k` and fit the exponent (a measured growth at these sizes, not an asymptotic
estimate).""")

code(r"""ks = [2, 3] if QUICK else [2, 3, 4]
counts = []
for k in ks:
    t0 = time.perf_counter(); q = hallway_polygon(k); c = len(q.arrangement)
    counts.append(c); print(f"k = {k}: n = {q.map.n_vertices}, cells = {c}, |Q| = {len(q.reference_points)} ({time.perf_counter() - t0:.1f} s)")
a = np.polyfit(np.log(ks), np.log(counts), 1)[0]
fig, ax = plt.subplots(1, 2, figsize=(13, 4))
ax[0].loglog(ks, counts, "o-", label=f"cells, fitted exponent {a:.2f}")
ax[0].loglog(ks, counts[0] * (np.array(ks) / ks[0]) ** 5, "--", label="k^5 through the first point")
ax[0].set_xlabel("k (bottom rooms)"); ax[0].set_ylabel("cells of the arrangement"); ax[0].legend()
ax[0].set_title("Fig. 4.2 hallway: arrangement size")
q.arrangement.plot(ax[1]); fig.tight_layout(); plt.show()""")

md(r"""## Theorem 3.1: the staircase from an ABSTRACT DECISION TREE instance

One stairstep per object, one protrusion per test; a positive test has a longer arm at the end of
its protrusion, which the robot sees only near the arm.  The theorem's reduction says the optimal
tree stays on its step and costs about `(2l + row)` per test: with `h'` the optimal ADT height (brute
force), `(h'-1)·step < opt <= h'·step`.""")

code(r"""single = adt_staircase([[1, 0], [0, 1]], d=2.0).solve("exact").objective
step = 2 * single + 0.5
for T in ([[1, 0], [0, 1]], [[1, 0], [0, 1], [0, 0]]):
    h = adt_height(T); q = adt_staircase(T, d=2.0); r = q.solve("exact", time_limit=120)
    print(f"tests {T}: h' = {h}, optimal tree {r.objective:.3f} m, interval ({(h - 1) * step:.3f}, {h * step:.3f}]: "
          f"{(h - 1) * step < r.objective <= h * step}")
fig, ax = plt.subplots(figsize=(7, 7)); r.solution.plot(ax); plt.show()""")

md(r"""## Fig. 5.2 analogue: the comb staircase

The paper's lower bound (every strategy needs `(k-1)` verification tours in the worst case) uses
protrusions on a circle, all ends at distance `d` from the centre.  Ours stand in a row (an
orthogonal analogue): chaining two probes is then cheaper than two round trips, and the exact tree
can beat `(k-1)·d` — the measured ratios below are for this analogue, not the paper's polygon.""")

code(r"""for k in ([2] if QUICK else [2, 3]):
    q = comb_staircase(k)
    out = run_all(q)""")

md(r"""## What this shows

* Every tree verifies (replayed with recomputed views for every hypothesis); MDL's and MDLR's
  travel stays within `(k-1)·d` for every hypothesis (Theorems 5.2/5.4), measured with the exact
  `d`, and their heights within `2(k-1)` times the optimal tree (Corollary 5.3).
* The bounds are worst cases: on four rooms MDL's tree is ~5× the optimum while nearest-informative
  and information-per-metre are near-optimal; on the Fig. 4.2 hallway MDL travels exactly `(k-1)·d`.
* Not built: Fig. 5.1's polygon (MDL's ratio to the optimal tree approaching `2(k-1)`), the paper's
  circular protrusions of Fig. 5.2, and the `2^k d` instance of the incremental strategy.
  The full tables are in `benchmarks/results/localization.md`.""")

nb = nbf.v4.new_notebook()
nb["cells"] = cells
nb["metadata"]["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nbf.write(nb, "notebooks/08_localization.ipynb")
print("wrote notebooks/08_localization.ipynb")
