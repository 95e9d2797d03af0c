"""Surveillance planning under SURFNav localisation uncertainty (thesis A6–A8, issue 16).

Tables, each beside the thesis's numbers (digest_003.md §7–§9):

1. A6's closed-path prediction for the 1-km square under the readings of ``S`` and ε;
2. A7's square scenario: the perimeter sweep, 50 runs per method (``--quick``: 3), mean ``L`` and
   ``E_max``, the best run ``E_best``, milliseconds, and every answer's ``E_max`` excess over the exact
   Pareto front over all goal orders (48 waypoints) at equal or shorter length; the anchor is
   ``simple`` measured in the same run (``E/E_simple``, ``L/L_simple``);
3. a Charles-Square **analogue** (14 generated goals) at ``d_p = 12 m``, the exact front for each
   method's best order over a 4-waypoint perimeter;
4. A8: local vs global landmark models (rectangle), a park-map analogue;
5. Monte-Carlo replay: success rates and mean goal distances (simulated; real-robot numbers are not
   reproducible);
6. timings: ``dadapt`` on 14 goals, the exact front for 6 goals × 16 waypoints.

Usage: ``python benchmarks/bench_surveillance.py [--quick]``; writes ``benchmarks/results/surveillance.md``.
"""

from __future__ import annotations

import argparse
import os
import time
from pathlib import Path

import numpy as np

from formulations.surveillance import (NoiseModel, SurveillanceTour, a7_square, a8_park_analogue, a8_rectangle,
                                       charles_square_analogue, closed_path_limit, pareto_front, replay)
from formulations.surveillance.examples import METHODS, method_runs, summarise_runs

RESULTS = Path(__file__).resolve().parent / "results" / "surveillance.md"


def table(rows, cols, fmt=None):
    fmt = fmt or {}
    out = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in rows:
        out.append("| " + " | ".join(fmt.get(c, "{}").format(r[c]) if not isinstance(r[c], str) else r[c]
                                      for c in cols) + " |")
    return "\n".join(out)


def a6_rows():
    sq = 250.0 * np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]])
    e = 0.0005
    rows = []
    for name, noise in [("JFR S = diag(s²ε², τ²), ε a std", NoiseModel(e, 0.1, 20.0, 2)),
                        ("JFR S, ε a variance (s²ε)", NoiseModel(np.sqrt(e), 0.1, 20.0, 2)),
                        ("A8 S = diag(sε², τ²), ε a std", NoiseModel(e, 0.1, 20.0, 1)),
                        ("A8 S, ε a variance (sε)", NoiseModel(np.sqrt(e), 0.1, 20.0, 1))]:
        lim = closed_path_limit(sq, noise)
        w = np.linalg.eigvalsh(lim.C)
        rows.append(dict(reading=name, sqrt_lmax=float(np.sqrt(w[-1])), sqrt_lmin=float(np.sqrt(w[0])),
                         sqrt_trace=float(np.sqrt(w.sum())), thesis="0.15 predicted, 0.14 measured"))
    return rows


def square_sweep(radii, runs, k):
    out = []
    for r in radii:
        p = a7_square(r, k)
        t0 = time.perf_counter()
        f = pareto_front(p)
        tf = time.perf_counter() - t0
        summ = summarise_runs(method_runs(p, runs=runs, front=f))
        base = summ[0]
        for s in summ:
            s.update(radius=r, E_ratio=s["E_best"] / base["E_best"], L_ratio=s["L_best"] / base["L_best"],
                     front_min=float(f.errors.min()), front_s=tf)
            out.append(s)
    return out


def main(quick: bool) -> str:
    runs = 3 if quick else 50
    k = 12 if quick else 48
    load = open("/proc/loadavg").read().split()[:3]
    md = ["# Surveillance planning under localisation uncertainty (A6–A8)", "",
          f"`python benchmarks/bench_surveillance.py{' --quick' if quick else ''}`; load average "
          f"{' '.join(load)} on {os.cpu_count()} cores at the start (timings are wall-clock on a shared machine).", ""]
    md += ["## 1. A6: closed-path prediction, square 1-km path (ρ = 20, τ = 0.1, ε = 0.0005)", "",
           table(a6_rows(), ["reading", "sqrt_lmax", "sqrt_lmin", "sqrt_trace", "thesis"],
                 {c: "{:.3f}" for c in ("sqrt_lmax", "sqrt_lmin", "sqrt_trace")}), "",
           "Only ε as a standard deviation comes near 0.15 m: JFR's own `S` gives sqrt(λ_max(C_∞)) = 0.160 m; "
           "A8's corrected `S` gives 0.100 m (the lateral τ floor) and 0.142 m as sqrt(trace). "
           "Reading ε as a variance gives 0.37–5.6 m.", ""]
    radii = (10.0, 19.0) if quick else (5.0, 10.0, 15.0, 19.0, 25.0, 30.0)
    sw = square_sweep(radii, runs, k)
    md += [f"## 2. A7 square scenario (side 50 m inferred, η = τ = 0.1, ρ = 20, S = diag(s²η², τ²)), "
           f"{runs} runs per method, {k} waypoints", "",
           table(sw, ["radius", "method", "runs", "L_mean", "E_mean", "E_best", "L_best", "E_ratio", "L_ratio",
                      "excess_mean", "excess_best", "front_min", "ms_mean"],
                 {c: "{:.3f}" for c in ("L_mean", "E_mean", "E_best", "L_best", "E_ratio", "L_ratio",
                                         "excess_mean", "excess_best", "front_min")} | {"ms_mean": "{:.1f}", "radius": "{:g}"}),
           "", "Thesis (A7 §V-A): uncertainty at the goals more than 2× lower at about +30 % length; lowest "
           "E_max = 1.94 m at the 19 m perimeter; dadapt 'competitive' with single-perim; tens of ms (C++). "
           "`excess` = E_max minus the exact front's least E_max at equal or shorter length (negative: "
           "better than the front's route class — the ring and the exact Thales points are outside it).", ""]
    best = min((s for s in sw if s["method"] != "simple"), key=lambda s: s["E_best"])
    md += [f"Lowest E_best over the sweep: {best['E_best']:.3f} m by {best['method']} at {best['radius']:g} m "
           f"(thesis 1.94 m at 19 m; the side was set from that optimum, see examples.py).", ""]
    # 3. Charles analogue
    p = charles_square_analogue(12.0, k)
    summ = summarise_runs(method_runs(p, runs=runs if quick else 20))
    md += _charles(summ, quick)
    md += _a8(runs)
    md += _replay(quick)
    md += _timings(quick)
    return "\n".join(md) + "\n"


def _charles(summ, quick):
    rows = []
    for s in summ:
        order = _order_of(s["best_route"])
        q = charles_square_analogue(12.0, 4)
        t0 = time.perf_counter()
        f = pareto_front(q, order=order, time_limit=60)
        s.update(front_s=time.perf_counter() - t0, excess4=f.excess(s["L_best"], s["E_best"]),
                 front_min=float(f.errors.min()))
        rows.append(s)
    return [f"## 3. Charles-Square analogue (14 generated goals, d_p = 12 m), {summ[0]['runs']} runs", "",
            table(rows, ["method", "runs", "L_mean", "E_mean", "E_best", "L_best", "excess4", "front_min", "ms_mean", "front_s"],
                  {c: "{:.3f}" for c in ("L_mean", "E_mean", "E_best", "L_best", "excess4", "front_min")}
                  | {"ms_mean": "{:.1f}", "front_s": "{:.1f}"}),
            "", "Thesis (A7 §V-A, the real site's 14 goals): best dadapt-ring L = 674.4 m, E = 2.85 m; best "
            "single-perim L = 641.5 m, E_max = 3.65 m; dadapt-ring better for perimeters 10–14 m. "
            "`excess4` = distance of the best run to the exact front **for its own goal order** over a "
            "4-waypoint perimeter (fronts of 14 goals with 6 or more waypoints per goal are out of reach of the label search in 60 s).", ""]


def _order_of(route):
    return [int(g) for g in np.argsort(route.visits)]


def _a8(runs):
    rows = []
    for lm in ("global", "points", "polygons"):
        p = a8_rectangle(lm)
        f = pareto_front(p, time_limit=120)
        summ = {s["method"]: s for s in summarise_runs(method_runs(p, ("simple", "dadapt-perim"), runs=min(runs, 20),
                                                                    front=f))}
        d, s = summ["dadapt-perim"], summ["simple"]
        rows.append(dict(model=lm, simple_E=s["E_best"], dadapt_E=d["E_best"], ratio=d["E_best"] / s["E_best"],
                         L_ratio=d["L_best"] / s["L_best"], dadapt_excess=d["excess_best"],
                         front_min=float(f.errors.min()), front_complete=str(f.complete)))
    park = a8_park_analogue()
    pf = pareto_front(park, time_limit=120)
    ps = {s["method"]: s for s in summarise_runs(method_runs(park, ("simple", "single-perim", "dadapt-perim", "dadapt-ring"),
                                                              runs=min(runs, 20), front=pf))}
    prow = [dict(method=m, E_best=s["E_best"], L_best=s["L_best"], excess_best=s["excess_best"],
                 excess_mean=s["excess_mean"], ms=s["ms_mean"]) for m, s in ps.items()]
    return ["## 4. A8: landmark models on the MMP5 rectangle (3.750 × 4.375 m, ρ = 7, η = 0.05, τ = 0.01)", "",
            table(rows, ["model", "simple_E", "dadapt_E", "ratio", "L_ratio", "dadapt_excess", "front_min", "front_complete"],
                  {c: "{:.4f}" for c in ("simple_E", "dadapt_E", "ratio", "L_ratio", "dadapt_excess", "front_min")}), "",
            "Thesis (A8 §V-B): local models predict a lower E_max than the global one; expected E_max ratio "
            "about 0.7, length ratio about 1.3. Our landmarks (room walls 1.5 m outside the goals) are invented.", "",
            "### Park-map analogue (5 goals, A8's P3AT noise ρ = 15, τ = 0.001, ε = 0.05, d_p = 5 m)", "",
            table(prow, ["method", "E_best", "L_best", "excess_best", "excess_mean", "ms"],
                  {"E_best": "{:.4f}", "L_best": "{:.2f}", "excess_best": "{:.4f}", "excess_mean": "{:.4f}", "ms": "{:.1f}"}),
            f"Exact front over all orders in the map ({len(pf)} points, least E_max {pf.errors.min():.4f} m). "
            "Thesis (A8 §V-A, real P3AT): dadapt's goals reached closer than simple's (0.58 vs 0.89 m).", ""]


def _replay(quick):
    sims = 300 if quick else 5000
    rows = []
    # A7 scenario B analogue: rectangle 3.750 x 4.375 m, perimeter 2.2 m, indoor rho = 5.5, eta = tau = 0.1
    g = np.array([[0, 0], [3.75, 0], [3.75, 4.375], [0, 4.375]])
    b = SurveillanceTour(g, 0, 2.2, 48, noise=NoiseModel(0.1, 0.1, 5.5, 2))
    radius = 1.25 * np.tan(np.radians(30))       # bottom camera, ~60 deg view, 1.0-1.5 m above the card
    for m in ("simple", "single-perim", "dadapt-perim"):
        best = summarise_runs(method_runs(b, (m,), runs=1 if m == "simple" else (3 if quick else 20)))[0]
        st = replay(b, best["best_route"], runs=sims, success_radius=radius, seed=1)
        rows.append(dict(scenario="A7 B analogue", method=m, E_max=best["E_best"], L=best["L_best"],
                         success=100 * st.overall_success, mean_dist=float(st.mean_distance.mean()),
                         thesis={"simple": "82.5 %", "dadapt-perim": "95.0 %", "single-perim": "E_max 0.5 m"}[m]))
    for name, p, th in (("A8 MMP5 rectangle", a8_rectangle("global"), {"simple": "16.6 cm", "dadapt-perim": "12.8 cm"}),
                        ("A8 park analogue", a8_park_analogue(), {"simple": "0.89 m", "dadapt-perim": "0.58 m"})):
        for m in ("simple", "dadapt-perim"):
            best = summarise_runs(method_runs(p, (m,), runs=1 if m == "simple" else (3 if quick else 20)))[0]
            st = replay(p, best["best_route"], runs=sims, success_radius=1.0, seed=1)
            rows.append(dict(scenario=name, method=m, E_max=best["E_best"], L=best["L_best"], success=np.nan,
                             mean_dist=float(st.mean_distance.mean()), thesis=th[m]))
    return [f"## 5. Simulated replay ({sims} runs of the best route per method; success within "
            f"{radius:.2f} m for A7 B)", "",
            table(rows, ["scenario", "method", "E_max", "L", "success", "mean_dist", "thesis"],
                  {"E_max": "{:.3f}", "L": "{:.2f}", "success": "{:.1f}", "mean_dist": "{:.3f}"}), "",
            "The thesis's numbers are real-robot measurements (AR.Drone cards, P3AT and MMP5 distances) and "
            "cannot be reproduced; the simulation replays the model itself, so only the direction of the "
            "change compares.", ""]


def _timings(quick):
    p = charles_square_analogue(12.0, 48)
    t = []
    for s in range(2 if quick else 10):
        t0 = time.perf_counter()
        p.solve("dadapt-ring", seed=s)
        t.append(time.perf_counter() - t0)
    g = np.random.default_rng(5).uniform(0, 80, (6, 2))
    q = SurveillanceTour(g, 0, 8.0, 16, noise=p.noise)
    t0 = time.perf_counter()
    pareto_front(q, order=list(range(6)))
    fixed = time.perf_counter() - t0
    t0 = time.perf_counter()
    f = pareto_front(q, time_limit=600)
    every = time.perf_counter() - t0
    rows = [dict(what="dadapt-ring, 14 goals × 48 waypoints (mean of runs)", seconds=float(np.mean(t)),
                 target="≤ 2 s (thesis < 0.4 s, C++)"),
            dict(what="exact front, 6 goals × 16 waypoints, one order", seconds=fixed, target="≤ 60 s"),
            dict(what=f"exact front, 6 goals × 16 waypoints, all 120 orders ({len(f)} points, complete={f.complete})",
                 seconds=every, target="≤ 60 s")]
    return ["## 6. Timings", "", table(rows, ["what", "seconds", "target"], {"seconds": "{:.2f}"}), ""]


if __name__ == "__main__":
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true")
    a = ap.parse_args()
    text = main(a.quick)
    print(text)
    if not a.quick:
        RESULTS.write_text(text)
