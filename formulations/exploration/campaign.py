"""A9's and A10's protocols on the thesis's own maps (the Stage bitmaps *cave* and *autolab*), run as
a resumable campaign that appends one CSV row per finished run.

* :func:`a9_jobs` — one robot, ``greedy`` and ``tsp-cost``, per (map, start pose, range) ``runs``
  paired runs (A9: 30 per configuration, 1,800 runs in all); a run's start is the Table I pose moved
  to a cell drawn uniformly within ``jitter_m`` (the Stage runs differ by simulation noise; our
  simulator is deterministic for a start, so the start is what varies), orientation 0°.
* :func:`a10_jobs` — teams of ``m`` robots on *autolab* (A10's map *jh* is not published), the four
  assignment strategies from the same perturbed starts, ``s_max`` steps between decisions.
* :func:`run_campaign` — runs the jobs not yet in the CSV (``workers`` processes), appending each
  row as it finishes, so an interrupted campaign keeps what finished.
* :func:`a9_stage_table`, :func:`a10_stage_table` — A9 Tables II/III and A10 Table I beside ours,
  with 95 % confidence intervals and a verdict per row under DESIGN.md's wording rule.

Simulated time: the simulator moves one cell per step.  Goal selection every ``replan_s`` seconds of
simulated time is ``round(speed · replan_s / resolution)`` steps; ``speed`` defaults to 0.4 m/s, the
speed A9's run times imply (about 100 m in 4 min on cave at 5 m, about 330 m in 15 min on autolab at
2 m, if Stage ran in real time).

References
----------
Faigl, thesis, A9 §IV, Tables I–III and A10 §IV, Tables I–II (digest §10–§11).
"""

from __future__ import annotations

import csv
import os
import time
from functools import lru_cache
from pathlib import Path

import numpy as np

from instances.stage_maps import STAGE_MAPS, load_stage_map
from solvers import solve

from .experiments import TEAM_STRATEGIES, confidence_interval, perturbed_starts
from .model import ExplorationMission

__all__ = ["a9_jobs", "a10_jobs", "run_job", "run_campaign", "read_campaign", "a9_rows", "a9_stage_table",
           "a9_claims", "a9_pooled_table", "a10_rows", "a10_stage_table", "a10_claims", "job_key", "THESIS_A9_TABLES",
           "THESIS_A10_TABLE", "THESIS_A10_SIGNS", "replanning_steps", "protocol_jobs", "sign_test", "COLUMNS"]

#: A9 Tables II (cave) and III (autolab): (range m, pose) -> (greedy avg, greedy stdev, TSP avg, TSP stdev, ratio %)
THESIS_A9_TABLES = {
    "cave": {
        (2.0, 1): (212.13, 13.49, 174.66, 3.77, 82.34), (2.0, 2): (200.41, 10.32, 177.09, 3.76, 88.36),
        (2.0, 3): (199.14, 9.40, 181.04, 3.78, 90.91), (2.0, 4): (206.98, 9.99, 184.86, 5.65, 89.31),
        (2.0, 5): (201.42, 9.13, 176.41, 4.06, 87.58), (3.0, 1): (146.59, 10.94, 129.49, 2.69, 88.33),
        (3.0, 2): (129.84, 10.72, 125.53, 5.16, 96.68), (3.0, 3): (148.93, 8.12, 137.79, 4.37, 92.52),
        (3.0, 4): (148.21, 14.16, 132.06, 5.87, 89.10), (3.0, 5): (134.95, 11.35, 125.93, 5.53, 93.32),
        (5.0, 1): (116.43, 6.05, 84.01, 2.08, 72.16), (5.0, 2): (108.49, 10.30, 78.45, 0.67, 72.30),
        (5.0, 3): (112.19, 11.27, 89.01, 0.86, 79.34), (5.0, 4): (110.69, 10.95, 88.32, 5.87, 79.79),
        (5.0, 5): (116.53, 8.94, 86.91, 1.48, 74.59)},
    "autolab": {
        (2.0, 1): (345.57, 19.37, 301.76, 5.97, 87.32), (2.0, 2): (355.02, 21.32, 300.44, 7.57, 84.63),
        (2.0, 3): (351.16, 16.98, 311.48, 4.97, 88.70), (2.0, 4): (354.13, 16.38, 299.03, 11.53, 84.44),
        (2.0, 5): (343.95, 17.37, 295.06, 8.27, 85.79), (3.0, 1): (244.08, 13.36, 217.71, 3.86, 89.20),
        (3.0, 2): (248.44, 10.07, 219.82, 2.24, 88.48), (3.0, 3): (247.51, 13.92, 231.25, 3.36, 93.43),
        (3.0, 4): (254.97, 10.50, 227.56, 2.90, 89.25), (3.0, 5): (251.67, 11.94, 223.20, 4.78, 88.69),
        (5.0, 1): (167.72, 10.46, 159.82, 1.72, 95.29), (5.0, 2): (165.77, 9.71, 157.57, 4.46, 95.06),
        (5.0, 3): (182.63, 10.12, 165.42, 1.56, 90.58), (5.0, 4): (187.53, 8.13, 167.36, 4.46, 89.25),
        (5.0, 5): (163.26, 10.93, 153.77, 5.12, 94.19)},
}
#: A10 Table I (map jh, s_max = 7): (rho m, m) -> mean L of greedy, iterative, hungarian, mtsp
THESIS_A10_TABLE = {
    (3.0, 3): (94.8, 81.9, 81.4, 69.6), (3.0, 5): (68.0, 55.6, 56.1, 47.7), (3.0, 7): (58.2, 50.4, 49.7, 44.5),
    (3.0, 10): (68.8, 40.7, 37.9, 42.5), (4.0, 3): (90.4, 74.9, 77.0, 58.9), (4.0, 5): (85.2, 53.6, 48.5, 46.2),
    (4.0, 7): (77.2, 49.3, 47.5, 44.1), (4.0, 10): (68.0, 40.0, 37.1, 40.6), (5.0, 3): (72.2, 66.9, 65.1, 54.6),
    (5.0, 5): (70.7, 58.6, 56.8, 45.4), (5.0, 7): (68.6, 51.7, 49.6, 43.2), (5.0, 10): (64.2, 39.7, 37.1, 40.9),
}

COLUMNS = ("study", "map", "pose", "rho_m", "fov", "robots", "smax", "run", "strategy", "seed", "start_cells",
           "L_m", "total_m", "steps", "decisions", "decision_s", "status", "wall_s", "load1")


def replanning_steps(resolution: float, speed: float = 0.4, replan_s: float = 1.0) -> int:
    """Steps (one cell each) between goal selections for a selection every ``replan_s`` seconds at
    ``speed`` m/s.

    Examples
    --------
    >>> replanning_steps(0.25), replanning_steps(0.1)
    (2, 4)
    """
    return max(1, int(round(speed * replan_s / resolution)))


def a9_jobs(maps=("cave", "autolab"), ranges_m=(2.0, 3.0, 5.0), runs: int = 30, resolution: float = 0.25,
            fov: float = 180.0, speed: float = 0.4, replan_s: float = 1.0, jitter_m: float = 1.0) -> list[dict]:
    """A9's jobs, ordered round by round (run 0 of every configuration, then run 1, ...), so a campaign
    stopped early has the same number of runs in every configuration (give or take one)."""
    jobs = []
    for k in range(runs):
        for name in maps:
            for rho in ranges_m:
                for pose in range(1, 6):
                    for strategy in ("greedy", "tsp-cost"):
                        jobs.append(dict(study="a9", map=name, pose=pose, rho_m=float(rho), fov=float(fov), robots=1,
                                         smax=replanning_steps(resolution, speed, replan_s), run=k, strategy=strategy,
                                         seed=k, resolution=resolution, jitter_m=jitter_m))
    return jobs


def a10_jobs(team_sizes=(3, 5, 7, 10), ranges_m=(3.0, 4.0, 5.0), runs: int = 20, smax: int = 7,
             resolution: float = 0.25, fov: float = 270.0, pose: int = 1, jitter_m: float = 1.0) -> list[dict]:
    """A10's jobs on autolab (team starts perturbed around Table I's ``pose``), round by round."""
    jobs = []
    for k in range(runs):
        for rho in ranges_m:
            for m in team_sizes:
                for strategy in TEAM_STRATEGIES:
                    jobs.append(dict(study="a10", map="autolab", pose=pose, rho_m=float(rho), fov=float(fov), robots=m,
                                     smax=int(smax), run=k, strategy=strategy, seed=k, resolution=resolution,
                                     jitter_m=jitter_m))
    return jobs


def job_key(job) -> tuple:
    """The identity of a job (a CSV row is matched on it when a campaign resumes)."""
    return (job["study"], job["map"], int(job["pose"]), float(job["rho_m"]), float(job["fov"]), int(job["robots"]),
            int(job["smax"]), int(job["run"]), job["strategy"])


@lru_cache(maxsize=8)
def _map(folder: str, name: str, resolution: float):
    return load_stage_map(folder, name, resolution)


def run_job(job: dict, folder) -> dict:
    """Run one job through :func:`solvers.solve` (the objective is the verified ``L``); its CSV row."""
    grid, poses = _map(str(folder), job["map"], float(job["resolution"]))
    base = poses[int(job["pose"]) - 1]
    # the start perturbation depends on the run only, so both (all) strategies of a run share it
    starts = perturbed_starts(grid, base, int(job["robots"]), 7919 * int(job["run"]) + int(job["pose"]),
                              radius=job["jitter_m"] / grid.resolution)
    rule = "a9" if job["study"] == "a9" else "a10"
    mission = ExplorationMission(grid, tuple(starts), sensor_range=job["rho_m"] / grid.resolution, fov=job["fov"],
                                 first_hit=True, replanning_period=int(job["smax"]), representatives=rule,
                                 name=f"{job['map']}-{job['study']}")
    t0 = time.perf_counter()
    r = solve(mission, job["strategy"], seed=int(job["seed"]))
    m = r.metrics or {}
    row = {k: job[k] for k in COLUMNS if k in job}
    row.update(start_cells=";".join(f"{a}:{b}" for a, b in starts), L_m=r.objective, total_m=m.get("total_m"),
               steps=m.get("steps"), decisions=m.get("decisions"), decision_s=m.get("decision_s"),
               status=r.status.name, wall_s=time.perf_counter() - t0, load1=os.getloadavg()[0])
    return row


def _worker(args):
    job, folder, deadline = args
    if deadline is not None and time.time() >= deadline:
        return None  # past the campaign's deadline: not started
    try:
        return run_job(job, folder)
    except Exception as exc:  # a failed run is a row too (status ERROR), never a silent gap
        row = {k: job[k] for k in COLUMNS if k in job}
        row.update(status=f"ERROR {type(exc).__name__}: {exc}"[:200])
        return row


def read_campaign(csv_path):
    """The campaign's rows as a DataFrame (empty when the file does not exist)."""
    import pandas as pd

    p = Path(csv_path)
    if not p.exists() or p.stat().st_size == 0:
        return pd.DataFrame(columns=list(COLUMNS))
    return pd.read_csv(p)


def run_campaign(jobs, csv_path, folder, workers: int = 1, deadline: float | None = None, log=None) -> int:
    """Run the ``jobs`` not yet in ``csv_path`` and append one row per finished run; returns the number
    of runs done now.  ``deadline`` (a ``time.time()`` value) stops handing out new jobs after it."""
    done = {job_key(r) for r in read_campaign(csv_path).to_dict("records") if str(r.get("status", "")).isupper()}
    todo = [j for j in jobs if job_key(j) not in done]
    path = Path(csv_path)
    new = not path.exists() or path.stat().st_size == 0
    count = 0
    args = [(j, str(folder), deadline) for j in todo]
    with open(path, "a", newline="") as fh:
        writer = csv.DictWriter(fh, fieldnames=list(COLUMNS), extrasaction="ignore")
        if new:
            writer.writeheader()
            fh.flush()
        pool = None
        if workers <= 1:
            results = map(_worker, args)
        else:
            import multiprocessing as mp

            pool = mp.get_context("fork").Pool(workers, maxtasksperchild=50)
            results = pool.imap_unordered(_worker, args, chunksize=1)
        try:
            for row in results:
                if row is None:
                    continue
                writer.writerow(row)
                fh.flush()
                count += 1
                if log is not None:
                    log(row)
        finally:
            if pool is not None:
                pool.terminate()
                pool.join()
    return count


def _ratio_ci(greedy, tsp):
    """Mean of the paired per-run ratios ``100 · tsp_k / greedy_k`` and its 95 % Student-t interval
    (A9's Ratio is the ratio of the means; the two agree when the spread is small, and the paired
    ratio's interval stays honest for a handful of runs, where a bootstrap would not)."""
    r = 100 * np.asarray(tsp, float) / np.asarray(greedy, float)
    mean, half = confidence_interval(r)
    return mean, mean - half, mean + half


def _pairs(df, keys, a: str, b: str):
    piv = df[df.status == "FEASIBLE"].pivot_table(index=keys, columns="strategy", values="L_m")
    if a not in piv or b not in piv:
        return piv.iloc[:0]
    return piv[[a, b]].dropna()


def a9_rows(df, protocol_runs: int = 30) -> list[dict]:
    """One record per (map, range, pose): our paired runs beside A9 Tables II/III, and the verdict."""
    out = []
    a9 = df[df.study == "a9"]
    for name, table in THESIS_A9_TABLES.items():
        for (rho, pose), (g_avg, g_sd, t_avg, t_sd, t_ratio) in table.items():
            sub = a9[(a9["map"] == name) & (a9.rho_m == rho) & (a9.pose == pose)]
            p = _pairs(sub, ["run"], "greedy", "tsp-cost")
            n = len(p)
            rec = dict(map=name, kind=STAGE_MAPS[name]["kind"], rho_m=rho, pose=pose, runs=n, thesis=(g_avg, g_sd, t_avg, t_sd, t_ratio))
            if n == 0:
                rec.update(verdict=f"not reproduced: 0 runs of {protocol_runs}")
                out.append(rec)
                continue
            gm, gh = confidence_interval(p["greedy"])
            tm, th = confidence_interval(p["tsp-cost"])
            ratio, lo, hi = _ratio_ci(p["greedy"], p["tsp-cost"])
            gsd = float(p["greedy"].std(ddof=1)) if n > 1 else float("nan")
            tsd = float(p["tsp-cost"].std(ddof=1)) if n > 1 else float("nan")
            shorter = hi < 100
            agrees = lo <= t_ratio <= hi
            if n < 2:
                what = f"one run, no CI (ratio {ratio:.1f} %)"
            elif not shorter:
                what = f"TSP not significantly shorter (CI reaches 100 %): ours {ratio:.1f} % vs thesis {t_ratio:.1f} %"
            elif agrees:
                what = "analogue: TSP shorter, thesis ratio inside our CI"
            else:
                what = f"analogue: TSP shorter, ratio differs (ours {ratio:.1f} % vs thesis {t_ratio:.1f} %)"
            prefix = f"not reproduced: {n} runs of {protocol_runs} — " if n < protocol_runs else ""
            rec.update(greedy=(gm, gh, gsd), tsp=(tm, th, tsd), ratio=(ratio, lo, hi), shorter=shorter, agrees=agrees,
                       verdict=prefix + what)
            out.append(rec)
    return out


def a9_stage_table(df, protocol_runs: int = 30) -> str:
    """Markdown: A9 Table II (cave) and III (autolab) beside ours, per (range, pose)."""
    lines = ["| map | ρ [m] | pose | runs | greedy thesis avg (sd) | greedy ours mean ± CI (sd) | TSP thesis avg (sd) | "
             "TSP ours mean ± CI (sd) | ratio thesis % | ratio ours % [95 % CI] | verdict |",
             "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in a9_rows(df, protocol_runs):
        g_avg, g_sd, t_avg, t_sd, t_ratio = r["thesis"]
        if r["runs"] == 0:
            lines.append(f"| {r['map']} | {r['rho_m']:g} | {r['pose']} | 0 | {g_avg:.1f} ({g_sd:.1f}) | — | "
                         f"{t_avg:.1f} ({t_sd:.1f}) | — | {t_ratio:.1f} | — | {r['verdict']} |")
            continue
        (gm, gh, gsd), (tm, th, tsd), (ratio, lo, hi) = r["greedy"], r["tsp"], r["ratio"]
        lines.append(f"| {r['map']} | {r['rho_m']:g} | {r['pose']} | {r['runs']} | {g_avg:.1f} ({g_sd:.1f}) | "
                     f"{gm:.1f} ± {gh:.1f} ({gsd:.1f}) | {t_avg:.1f} ({t_sd:.1f}) | {tm:.1f} ± {th:.1f} ({tsd:.1f}) | "
                     f"{t_ratio:.1f} | {ratio:.1f} [{lo:.1f}, {hi:.1f}] | {r['verdict']} |")
    return "\n".join(lines)


def a9_pooled_table(df, protocol_runs: int = 30) -> str:
    """Markdown: per (map, range) all poses' paired runs pooled (the headline rows), beside the mean
    and range of A9's five ratios."""
    lines = ["| map | ρ [m] | pairs (of 150) | greedy ours [m] | TSP ours [m] | ratio ours % [95 % CI] | "
             "thesis ratio % mean (5 poses: min–max) | verdict |", "|---|---|---|---|---|---|---|---|"]
    a9 = df[df.study == "a9"]
    for name, table in THESIS_A9_TABLES.items():
        for rho in (2.0, 3.0, 5.0):
            ref = [v[4] for (r, _), v in table.items() if r == rho]
            sub = a9[(a9["map"] == name) & (a9.rho_m == rho)]
            p = _pairs(sub, ["pose", "run"], "greedy", "tsp-cost")
            n = len(p)
            t_mean = float(np.mean(ref))
            if n < 2:
                lines.append(f"| {name} | {rho:g} | {n} | — | — | — | {t_mean:.1f} ({min(ref):.1f}–{max(ref):.1f}) | "
                             f"not reproduced: {n} runs of {5 * protocol_runs} |")
                continue
            gm, gh = confidence_interval(p["greedy"])
            tm, th = confidence_interval(p["tsp-cost"])
            ratio, lo, hi = _ratio_ci(p["greedy"], p["tsp-cost"])
            if hi >= 100:
                what = f"TSP not significantly shorter: ours {ratio:.1f} % vs thesis {t_mean:.1f} %"
            elif lo <= t_mean <= hi:
                what = "analogue: TSP shorter, thesis mean ratio inside our CI"
            else:
                what = f"analogue: TSP shorter, ratio differs (ours {ratio:.1f} % vs thesis {t_mean:.1f} %)"
            short = f"not reproduced: {n} runs of {5 * protocol_runs} — " if n < 5 * protocol_runs else ""
            lines.append(f"| {name} | {rho:g} | {n} | {gm:.1f} ± {gh:.1f} | {tm:.1f} ± {th:.1f} | {ratio:.1f} "
                         f"[{lo:.1f}, {hi:.1f}] | {t_mean:.1f} ({min(ref):.1f}–{max(ref):.1f}) | {short}{what} |")
    return "\n".join(lines)


def a9_claims(df, protocol_runs: int = 30) -> str:
    """Markdown list: A9's four claims (digest §10) against our rows."""
    rows = [r for r in a9_rows(df, protocol_runs) if r["runs"] >= 2]
    if not rows:
        return "- no configuration has two paired runs yet"
    n_runs = sorted({r["runs"] for r in rows})
    shorter = sum(r["shorter"] for r in rows)
    mean_shorter = sum(r["ratio"][0] < 100 for r in rows)
    longer = sum(r["ratio"][1] > 100 for r in rows)
    c1 = ("does not hold: TSP significantly longer somewhere" if longer else
          "holds" if shorter == len(rows) == 30 else f"not established with {n_runs[0]}–{n_runs[-1]} runs")
    best = min(rows, key=lambda r: r["ratio"][0])
    spread = sum(r["tsp"][2] < r["greedy"][2] for r in rows)
    by = {}
    for r in rows:
        by.setdefault((r["map"], r["rho_m"]), []).append(r["ratio"][0])
    mean_ratio = {k: float(np.mean(v)) for k, v in by.items()}
    trend = "; ".join(f"{m} {rho:g} m: {v:.1f} %" for (m, rho), v in sorted(mean_ratio.items()))
    c3 = []
    for name in THESIS_A9_TABLES:
        vals = [mean_ratio.get((name, rho)) for rho in (2.0, 3.0, 5.0)]
        if None in vals:
            continue
        if STAGE_MAPS[name]["kind"] == "office":  # thesis: the smaller the range, the larger the gain
            ok = vals[0] < vals[1] < vals[2]
            c3.append(f"{name} (office): {'holds' if ok else 'does not hold'} (thesis: ratio grows with the range)")
        else:  # open space: the largest range gives the largest gain
            ok = vals[2] == min(vals)
            c3.append(f"{name} (open): {'holds' if ok else 'does not hold'} (thesis: 5 m gives the best ratio)")
    return "\n".join([
        f"- runs per configuration: {n_runs[0]}–{n_runs[-1]} of {protocol_runs}; configurations with ≥ 2 runs: {len(rows)} of 30.",
        f"- Claim 1 (TSP shorter in all 30 configurations): TSP shorter on average in {mean_shorter}, significantly "
        f"(ratio CI below 100 %) in {shorter}, significantly longer in {longer} of {len(rows)} — {c1}.",
        f"- Claim 2 (best ratio about 72 %, cave 5 m): our best ratio {best['ratio'][0]:.1f} % ({best['map']}, "
        f"{best['rho_m']:g} m, pose {best['pose']}) — "
        + ("holds" if abs(best["ratio"][0] - 72.0) <= 2.0 and (best["map"], best["rho_m"]) == ("cave", 5.0) else
           f"not reproduced: ours {best['ratio'][0]:.1f} % ({best['map']} {best['rho_m']:g} m) vs thesis ≈ 72 % (cave 5 m)")
        + ".",
        f"- Claim 3 (larger gains at smaller ranges, except open space at a large range): mean ratio per map and "
        f"range: {trend} — " + "; ".join(c3) + ".",
        f"- Claim 4 (TSP's spread smaller than greedy's): TSP's standard deviation smaller in {spread} of {len(rows)} — "
        f"{'holds' if spread == len(rows) else 'does not hold'}.",
    ])


def sign_test(a, b, alpha: float = 0.001) -> tuple[str, float]:
    """A10 Table II's mark for ``a`` against ``b`` (paired runs): ``+`` a shorter, ``-`` longer, ``=``
    not different at ``alpha`` (two-sided Wilcoxon signed-rank test), and the p-value."""
    from scipy import stats

    a, b = np.asarray(a, float), np.asarray(b, float)
    if a.size < 2 or np.allclose(a, b):
        return "=", 1.0
    p = float(stats.wilcoxon(a, b).pvalue)
    if p >= alpha:
        return "=", p
    return ("+" if np.median(a - b) < 0 else "-"), p


#: A10 Table II: (rho, m) -> marks for iterative vs greedy, hungarian vs iterative, mtsp vs hungarian
THESIS_A10_SIGNS = {(rho, m): ("+", "+" if m == 10 else "=", "-" if m == 10 else ("=" if (rho, m) == (4.0, 5) else "+"))
                    for rho in (3.0, 4.0, 5.0) for m in (3, 5, 7, 10)}


def a10_rows(df, protocol_runs: int = 20) -> list[dict]:
    """One record per (ρ, m) of the A10 study: means, CIs, sd, paired Wilcoxon marks."""
    out = []
    a10 = df[(df.study == "a10")]
    for (rho, m), ref in THESIS_A10_TABLE.items():
        sub = a10[(a10.rho_m == rho) & (a10.robots == m) & (a10.smax == 7)]
        piv = sub[sub.status == "FEASIBLE"].pivot_table(index="run", columns="strategy", values="L_m")
        piv = piv.reindex(columns=list(TEAM_STRATEGIES)).dropna()
        rec = dict(rho_m=rho, robots=m, runs=len(piv), thesis=ref, thesis_signs=THESIS_A10_SIGNS[(rho, m)])
        if len(piv) >= 2:
            rec["stats"] = {s: (*confidence_interval(piv[s]), float(piv[s].std(ddof=1))) for s in TEAM_STRATEGIES}
            rec["signs"] = tuple(sign_test(piv[a], piv[b]) for a, b in (("iterative", "greedy"), ("hungarian", "iterative"),
                                                                    ("mtsp", "hungarian")))
            rec["best"] = min(TEAM_STRATEGIES, key=lambda s: rec["stats"][s][0])
        out.append(rec)
    return out


def a10_stage_table(df, protocol_runs: int = 20) -> str:
    """Markdown: A10 Tables I and II (map jh) beside ours on autolab."""
    head = " | ".join(f"{s} L ± CI (sd)" for s in TEAM_STRATEGIES)
    lines = [f"| ρ [m] | m | runs | {head} | best (thesis) | I vs G, H vs I, M vs H: ours (thesis) | verdict |",
             "|---|---|---|" + "---|" * len(TEAM_STRATEGIES) + "---|---|---|"]
    for r in a10_rows(df, protocol_runs):
        ref = r["thesis"]
        t_best = TEAM_STRATEGIES[int(np.argmin(ref))]
        if "stats" not in r:
            lines.append(f"| {r['rho_m']:g} | {r['robots']} | {r['runs']} | " + " | ".join(f"— ({v:.1f})" for v in ref)
                         + f" | — ({t_best}) | — ({', '.join(r['thesis_signs'])}) | not reproduced: {r['runs']} runs of {protocol_runs} |")
            continue
        cells = [f"{mu:.1f} ± {h:.1f} ({sd:.1f}); thesis {v:.1f}" for (mu, h, sd), v in zip(r["stats"].values(), ref)]
        ours = ", ".join(f"{s} (p={p:.1e})" for s, p in r["signs"])
        same = r["best"] == t_best
        verdict = (f"not reproduced: {r['runs']} runs of {protocol_runs}; " if r["runs"] < protocol_runs else "") + \
            (f"analogue (autolab, not jh): best is {r['best']} as in the thesis" if same else
             f"not reproduced: best is {r['best']}, thesis {t_best}")
        lines.append(f"| {r['rho_m']:g} | {r['robots']} | {r['runs']} | " + " | ".join(cells) +
                     f" | {r['best']} ({t_best}) | {ours} ({', '.join(r['thesis_signs'])}) | {verdict} |")
    return "\n".join(lines)


def a10_claims(df, protocol_runs: int = 20) -> str:
    """Markdown list: A10's claims 1–4 (digest §11) against our rows."""
    rows = [r for r in a10_rows(df, protocol_runs) if "stats" in r]
    if not rows:
        return "- no A10 setting has two runs yet"
    small = [r for r in rows if r["robots"] <= 7]
    big = [r for r in rows if r["robots"] == 10]
    c1 = [r for r in small if r["best"] == "mtsp"]
    c1s = [r for r in small if r["signs"][2][0] == "+"]
    c2 = [r for r in big if r["stats"]["hungarian"][0] < r["stats"]["mtsp"][0]]
    c3 = [r for r in small if r["signs"][1][0] == "="]
    worst = [r for r in rows if max(TEAM_STRATEGIES, key=lambda s: r["stats"][s][0]) == "greedy"]
    var = [r for r in rows if max(TEAM_STRATEGIES, key=lambda s: r["stats"][s][2]) == "greedy"]

    def verdict(k, n):
        return "holds" if n and k == n else ("does not hold" if k < n else "not measured")
    runs = sorted({r["runs"] for r in rows})
    # the exact two-sided signed-rank test's smallest p-value is 2 / 2**n: p < 0.001 needs n >= 11 pairs
    testable = runs[0] >= 11
    untested = "" if testable else f" (with {runs[0]} pairs the signed-rank test cannot reach p < 0.001: it needs ≥ 11)"
    return "\n".join([
        f"- runs per setting: {runs[0]}–{runs[-1]} of {protocol_runs}; settings measured: {len(rows)} of 12.",
        f"- Claim 1 (MTSP shortest mean L for m ≤ 7 at every ρ): MTSP has the shortest mean in {len(c1)} of {len(small)} "
        f"settings — {verdict(len(c1), len(small))} on the means; significantly shorter than Hungarian (Wilcoxon "
        f"p < 0.001) in {len(c1s)} of {len(small)}{untested}.",
        f"- Claim 2 (Hungarian better for m = 10): Hungarian's mean below MTSP's in {len(c2)} of {len(big)} — "
        f"{verdict(len(c2), len(big))} on the means.",
        f"- Claim 3 (Iterative and Hungarian statistically identical for m ≤ 7): '=' at p < 0.001 in {len(c3)} of "
        f"{len(small)} — " + (verdict(len(c3), len(small)) if testable else "not testable" + untested) + ".",
        f"- Claim 4 (Greedy the worst and the most variable): worst mean in {len(worst)}, largest sd in {len(var)} of "
        f"{len(rows)} — {verdict(min(len(worst), len(var)), len(rows))}.",
        f"- Table II's marks matched (all three per setting): {sum(tuple(s for s, _ in r['signs']) == r['thesis_signs'] for r in rows)} "
        f"of {len(rows)}; Iterative significantly shorter than Greedy (thesis: '+' in all 12) in "
        f"{sum(r['signs'][0][0] == '+' for r in rows)} of {len(rows)}.",
    ])


def protocol_jobs(a9_runs: int = 30, a10_runs: int = 20, a10_ranges=(3.0, 4.0, 5.0), resolution: float = 0.25) -> list[dict]:
    """A9's and A10's jobs interleaved round by round (A9 run k of all 30 configurations, then A10
    perturbation k of all 12 settings), so a campaign cut short keeps balanced counts in both."""
    a9 = a9_jobs(runs=a9_runs, resolution=resolution)
    a10 = a10_jobs(runs=a10_runs, ranges_m=a10_ranges, resolution=resolution)
    jobs = []
    for k in range(max(a9_runs, a10_runs)):
        jobs += [j for j in a9 if j["run"] == k] + [j for j in a10 if j["run"] == k]
    return jobs
