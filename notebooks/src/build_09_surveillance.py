"""Builds notebooks/09_surveillance.ipynb (run from the repository root, then execute it with
``python notebooks/src/execute.py notebooks/09_surveillance.ipynb``; NAVOPT_QUICK=1 shrinks it)."""

import nbformat as nbf

cells = []
md = lambda s: cells.append(nbf.v4.new_markdown_cell(s))  # noqa: E731
code = lambda s: cells.append(nbf.v4.new_code_cell(s))  # noqa: E731

md(r"""# 09 — Surveillance planning under localisation uncertainty (thesis A6–A8)

A robot taught a closed route replays it with SURFNav (odometry for distance, landmarks for heading).
Its position covariance evolves per segment, `A_{i+1} = N_i A_i N_iᵀ + T_i`
(`formulations.surveillance.covariance`); a route that reaches every goal through a well-chosen
**auxiliary waypoint** on a perimeter arrives more precisely at a modest cost in length
(`formulations.surveillance.SurveillanceTour`, criteria `L` and `E_max = max_g sqrt(λ_max(A_g))`).

What is reproduced, what is an analogue:
* A6's theorem and its 0.15 m prediction: the thesis's own data (a square 1-km path).
* A7's square scenario: coordinates not published; the 50 m side is **inferred** from A7's 19 m optimum
  (see `examples.py`), so the 19 m optimum is not independent; 50 runs per method as A7.
* Charles Square (A7: 14 goals, A8: 5 goals in a park map): **analogues**, generated goals and map.
* Real-robot numbers (82.5 % → 95 %, 0.89 → 0.58 m, 16.6 → 12.8 cm) cannot be reproduced; the
  Monte-Carlo replay simulates the model and compares trends only.

Every SOM answer carries its distance to the exact Pareto front (labels with Loewner-order dominance,
`formulations.surveillance.exact`).  `NAVOPT_QUICK=1` shrinks run counts and waypoint sets.""")

code(r"""import os, time
import numpy as np
import pandas as pd
import matplotlib.pyplot as plt
from formulations.surveillance import (NoiseModel, SurveillanceTour, a7_square, a8_park_analogue, a8_rectangle,
                                       charles_square_analogue, closed_path_limit, pareto_front, propagate, replay)
from formulations.surveillance.examples import METHODS, method_runs, summarise_runs
QUICK = os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")
RUNS = 3 if QUICK else 50
K = 12 if QUICK else 48
pd.set_option("display.precision", 3)
def frame(summ):
    return pd.DataFrame([{k: v for k, v in s.items() if k != "best_route"} for s in summ])""")

md(r"""## A6: the closed-path theorem and the 0.15 m prediction

A back-and-forth line never corrects its longitudinal error (the loop transfer has eigenvalue 1);
a square does, and the limit `C_∞` solves the discrete Lyapunov equation.  For the 1-km square
(ρ = 20, τ = 0.1, ε = 0.0005) only ε read as a **standard deviation** gives a value near A6's 0.15 m.""")

code(r"""noise = NoiseModel(0.1, 0.1, 5.5)
line = np.array([[0, 0], [5, 0], [0, 0]], float)
square = np.array([[0, 0], [5, 0], [5, 5], [0, 5], [0, 0]], float)
loops = 20
fig, ax = plt.subplots(figsize=(6, 3.5))
for name, path in (("back-and-forth line", line), ("square", square)):
    full = np.vstack([path] + [path[1:]] * (loops - 1))
    A = propagate(full, noise)[::len(path) - 1]
    ax.plot(np.arange(len(A)), np.sqrt(np.trace(A, axis1=1, axis2=2)), "o-", ms=3, label=name)
    lim = closed_path_limit(path, noise)
    if lim.finite:
        ax.axhline(np.sqrt(np.trace(lim.C)), color="k", ls=":", label="square: sqrt(trace C∞)")
ax.set_xlabel("loops"); ax.set_ylabel("sqrt(trace A) at the start [m]"); ax.legend(); ax.set_title("A6 Theorem 1: line diverges, square converges")
plt.show()
sq = 250.0 * np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
rows = []
for name, nm in [("JFR S=diag(s²ε²,τ²), ε std", NoiseModel(5e-4, 0.1, 20, 2)), ("JFR S, ε variance", NoiseModel(np.sqrt(5e-4), 0.1, 20, 2)),
                 ("A8 S=diag(sε²,τ²), ε std", NoiseModel(5e-4, 0.1, 20, 1)), ("A8 S, ε variance", NoiseModel(np.sqrt(5e-4), 0.1, 20, 1))]:
    w = np.linalg.eigvalsh(closed_path_limit(sq, nm).C)
    rows.append(dict(reading=name, sqrt_lambda_max=np.sqrt(w[-1]), sqrt_trace=np.sqrt(w.sum()), thesis="0.15 (measured 0.14)"))
pd.DataFrame(rows)""")

md(r"""## A7's square scenario at the 19 m perimeter

The four path variants (A7 §V) beside the exact Pareto front over all goal orders (one waypoint per
goal out of `K` per perimeter).  Ellipses are the 1-σ covariances at the goals, drawn 4× enlarged as
in the thesis.""")

code(r"""p = a7_square(19.0, K)
t0 = time.perf_counter(); front = pareto_front(p); t_front = time.perf_counter() - t0
rows = method_runs(p, runs=RUNS, front=front)
summ = summarise_runs(rows)
fig, axes = plt.subplots(1, 4, figsize=(18, 4.5))
for ax, s in zip(axes, summ):
    s["best_route"].plot(ax=ax, scale=4)
plt.tight_layout(); plt.show()
ax = front.plot(points={m: [(r["L"], r["E_max"]) for r in rows if r["method"] == m] for m in METHODS})
ax.set_title(f"square, d_p = 19 m: exact front ({len(front)} points, {t_front:.1f} s) and {RUNS} runs per method"); plt.show()
frame(summ)""")

md(r"""## The perimeter sweep (A7 Fig. 3), `RUNS` runs per method

`excess` = a run's `E_max` minus the exact front's least `E_max` at equal or shorter length
(negative: better than the front's route class; the ring and the exact Thales points are outside it).""")

code(r"""radii = (10.0, 19.0) if QUICK else (5.0, 10.0, 15.0, 19.0, 22.0, 25.0, 30.0)
sweep = []
for r in radii:
    q = a7_square(r, K)
    f = pareto_front(q)
    for s in summarise_runs(method_runs(q, runs=RUNS, front=f)):
        s.update(radius=r, front_min=float(f.errors.min()))
        sweep.append(s)
sw = frame(sweep)
fig, axes = plt.subplots(1, 2, figsize=(12, 4))
for m in METHODS:
    d = sw[sw.method == m]
    axes[0].plot(d.radius, d.E_mean, "o-", label=m); axes[1].plot(d.radius, d.L_mean, "o-", label=m)
axes[0].plot(sw.radius.unique(), sw.groupby("radius").front_min.first(), "k--", label="exact front min")
axes[0].set_xlabel("perimeter radius [m]"); axes[0].set_ylabel("mean E_max [m]"); axes[0].legend()
axes[1].set_xlabel("perimeter radius [m]"); axes[1].set_ylabel("mean L [m]"); axes[1].legend()
axes[0].set_title("A7 square: E_max vs perimeter"); axes[1].set_title("A7 square: L vs perimeter"); plt.show()
simple = sw[sw.method == "simple"].set_index("radius")
sw["E_vs_simple"] = sw.E_best / sw.radius.map(simple.E_best)
sw["L_vs_simple"] = sw.L_best / sw.radius.map(simple.L_best)
sw[["radius", "method", "runs", "L_mean", "E_mean", "E_best", "L_best", "E_vs_simple", "L_vs_simple", "excess_mean", "front_min", "ms_mean"]]""")

code(r"""best = sw[sw.method != "simple"].sort_values("E_best").iloc[0]
print(f"lowest E_best: {best.E_best:.3f} m by {best.method} at {best.radius:g} m  (A7: 1.94 m at 19 m)")
r19 = sw[sw.radius == 19.0]
print(r19[["method", "E_vs_simple", "L_vs_simple"]].to_string(index=False))
print("A7: more than 2x lower uncertainty at about +30 % length; dadapt 'competitive' with single-perim")""")

md(r"""## Charles-Square **analogue** (14 generated goals, d_p = 12 m)

A7's site has no published coordinates.  The exact front for 14 goals is computed per method's best
goal order over a coarse 4-waypoint perimeter (the label search does not reach 14 goals × 48).""")

code(r"""c = charles_square_analogue(12.0, K)
crows = summarise_runs(method_runs(c, runs=3 if QUICK else 20))
for s in crows:
    order = [int(g) for g in np.argsort(s["best_route"].visits)]
    f4 = pareto_front(charles_square_analogue(12.0, 4), order=order, time_limit=60)
    s["excess_4wp_front"] = f4.excess(s["L_best"], s["E_best"])
fig, axes = plt.subplots(1, 2, figsize=(13, 5))
crows[3]["best_route"].plot(ax=axes[0], scale=4); crows[1]["best_route"].plot(ax=axes[1], scale=4)
plt.show()
print("A7 (real site): best dadapt-ring L = 674.4 m, E = 2.85 m; best single-perim L = 641.5 m, E_max = 3.65 m")
frame(crows)""")

md(r"""## A8: local vs global landmark models, and a park map with obstacles

The MMP5 rectangle (3.750 × 4.375 m, ρ = 7, η = 0.05, τ = 0.01, several perimeters); invented
landmarks on the room's walls 1.5 m outside the goals (points with a 60° field of view, or the walls
as polygons).  A8's claim: the local models predict a lower `E_max` than the global one.""")

code(r"""lrows = []
for lm in ("global", "points", "polygons"):
    q = a8_rectangle(lm, waypoints_per_goal=8 if QUICK else 24)
    f = pareto_front(q, time_limit=120)
    for s in summarise_runs(method_runs(q, ("simple", "dadapt-perim"), runs=3 if QUICK else 20, front=f)):
        lrows.append(dict(model=lm, method=s["method"], E_best=s["E_best"], L_best=s["L_best"],
                          excess_best=s["excess_best"], front_min=float(f.errors.min())))
lt = pd.DataFrame(lrows)
lt""")

code(r"""park = a8_park_analogue(waypoints_per_goal=8 if QUICK else 16)
pf = pareto_front(park, time_limit=120)
prs = summarise_runs(method_runs(park, ("simple", "single-perim", "dadapt-perim"), runs=2 if QUICK else 20, front=pf))
fig, axes = plt.subplots(1, 3, figsize=(18, 5))
for ax, s in zip(axes, prs):
    s["best_route"].plot(ax=ax, scale=4)
plt.tight_layout(); plt.show()
pf.plot(points={s["method"]: [(s["L_best"], s["E_best"])] for s in prs}); plt.show()
frame(prs)""")

md(r"""## Simulated replay (the counterpart of A7's reliability table and A8's goal distances)

A7 scenario B analogue: the 3.750 × 4.375 m rectangle, perimeter 2.2 m, indoor ρ = 5.5, η = τ = 0.1;
a visit succeeds when the robot is within 1.25 m · tan 30° ≈ 0.72 m of the card (bottom camera of
~60° at 1.0–1.5 m).  This is a simulation of the model, not of the AR.Drone.""")

code(r"""g = np.array([[0, 0], [3.75, 0], [3.75, 4.375], [0, 4.375]])
b = SurveillanceTour(g, 0, 2.2, K, noise=NoiseModel(0.1, 0.1, 5.5, 2))
radius = 1.25 * np.tan(np.radians(30))
rep = []
for m in ("simple", "single-perim", "dadapt-perim"):
    s = summarise_runs(method_runs(b, (m,), runs=1 if m == "simple" else (3 if QUICK else 20)))[0]
    st = replay(b, s["best_route"], runs=500 if QUICK else 5000, success_radius=radius, seed=1)
    rep.append(dict(method=m, E_max=s["E_best"], L=s["L_best"], success_pct=100 * st.overall_success,
                    per_goal=np.round(100 * st.success_rate, 1).tolist(), mean_distance=st.mean_distance.mean()))
print("A7 Table II (real AR.Drone): simple 82.5 %, dadapt-perim 95.0 %")
pd.DataFrame(rep)""")

md(r"""## Summary (numbers of the full run; `benchmarks/results/surveillance.md` holds the tables)

* **A6, 0.15 m**: only ε read as a standard deviation comes near it — JFR's printed `S = diag(s²ε², τ²)` gives
  sqrt(λ_max(C_∞)) = **0.160 m**; ε as a variance gives 5.59 m; A8's corrected `S` gives 0.100 m. The theorem
  (line diverges, square and random polygons converge) holds and is a test.
* **A7 square** (side inferred from the 19 m optimum, so that optimum is not independent): at 19 m the best
  runs are 2.59× (single-perim, +30.5 % length), 2.18× (dadapt-ring, +26.8 %) and 2.13× (dadapt-perim) below
  `simple`'s E_max — **"more than 2× lower at about +30 %" holds**; the lowest E_max is 1.938 m at 19 m (thesis
  1.94 m). single-perim lies on the exact front (excess ≤ 0.002 m); dadapt's best runs are 0.10–0.16 m above
  it at 19 m and worse than single-perim at every radius except 15 m — consistent with A7's own conclusion
  that single-perim is better in most cases; "competitive" only near 15 m.
* **Charles-Square analogue** (generated goals): best dadapt-ring E = 2.57 m at L = 699 m vs best single-perim
  3.80 m at 712 m — the thesis's "about one metre lower" (2.85 vs 3.65 m) holds as a trend; unlike A7, our
  dadapt-ring is also better on average (3.55 vs 3.88 m).
* **A8 local vs global**: the local models predict a lower E_max than the global one for dadapt's best route
  (0.100 / 0.106 vs 0.114 m) — **holds** with our invented wall landmarks; the dadapt/simple ratio is
  0.85–0.94 (thesis about 0.7) at a length ratio of 1.03–1.08 (thesis about 1.3): a smaller effect.
* **Park-map analogue**: dadapt improves E_max only 5 % over simple (0.378 vs 0.400 m); single-perim 0.263 m,
  the exact front reaches 0.233 m. A8's benefit of dadapt in a park is weak here.
* **Replay (simulated, trends only)**: A7 scenario-B analogue success 88.3 % → 96.5 % with dadapt-perim
  (thesis, real AR.Drone: 82.5 % → 95.0 %) — same direction. MMP5 rectangle: mean goal distance 0.101 →
  0.104 m, **no gain** (thesis, real MMP5: 16.6 → 12.8 cm) — does not reproduce in simulation. Park analogue:
  0.277 → 0.268 m (−3 %; thesis, real P3AT: −35 %).
* **Timings** (load ≈ 5 on 2 cores): dadapt-ring 0.69 s on 14 goals × 48 waypoints (target ≤ 2 s); the exact
  front for 6 goals × 16 waypoints 1.1 s for one order and 42.5 s over all 120 orders (target ≤ 60 s).""")

nb = nbf.v4.new_notebook()
nb["cells"] = cells
nb["metadata"]["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nbf.write(nb, "notebooks/09_surveillance.ipynb")
print("wrote notebooks/09_surveillance.ipynb")
