"""A10's planning-period study (thesis A10 §IV-A.1, Fig. 3) on autolab: how ``s_max`` — the number of
navigation steps executed between two goal assignments — changes the longest travelled distance
``L`` of a team of ``m = 7`` robots at ``ρ = 3`` m, for the four assignment strategies.

A10 ran it on *jh* (not published) with 20 perturbations per ``s_max`` and 14,280 trials; the text
gives neither the ``s_max`` values nor the numbers (they are only in Fig. 3), but 14,280 trials /
(20 perturbations × (1 + 1 + 20 + 20) trials) = 17 values.  Its claims: "a smaller value of ``s_max``
generally provides better results" and "for all tested values of ``s_max`` the proposed MTSP method
provides superior results"; the computational times are "competitive in the total".

* :func:`a10_smax_jobs` — the study's jobs, in the format of :mod:`.campaign` (so they run through
  :func:`~formulations.exploration.campaign.run_campaign`, resumable, into the same CSV; the
  ``s_max = 7`` rows of the main comparison are reused, they are the same jobs).
* :func:`a10_smax_rows`, :func:`a10_smax_table`, :func:`a10_smax_claims` — per ``s_max`` the means
  with 95 % t-intervals, MTSP against Hungarian by the paired Wilcoxon test at A10's ``p < 0.001``,
  the decision time per run, and the claims' verdicts.

References
----------
Faigl, thesis, A10 §IV-A.1 and Fig. 3 (digest §11).
"""

from __future__ import annotations

import numpy as np

from .campaign import a10_jobs, sign_test
from .experiments import TEAM_STRATEGIES, confidence_interval

__all__ = ["SMAX_VALUES", "a10_smax_jobs", "a10_smax_rows", "a10_smax_table", "a10_smax_claims"]

#: Our planning periods (steps of one 0.25 m cell); A10's 17 values are not given in its text.
SMAX_VALUES = (1, 2, 3, 5, 7, 10, 14, 20)


def a10_smax_jobs(smax_values=SMAX_VALUES, runs: int = 20, robots: int = 7, rho_m: float = 3.0,
                  resolution: float = 0.25) -> list[dict]:
    """The study's jobs, perturbation by perturbation (every ``s_max`` of run ``k`` before run ``k + 1``).

    Examples
    --------
    >>> jobs = a10_smax_jobs((1, 7), runs=2)
    >>> len(jobs), sorted({j["smax"] for j in jobs}), {j["robots"] for j in jobs}
    (16, [1, 7], {7})
    >>> a10_smax_jobs((0, 7))
    Traceback (most recent call last):
    ...
    ValueError: smax_values must be positive whole numbers of steps, got (0, 7)
    """
    values = tuple(smax_values)
    if not values or not all(isinstance(v, (int, np.integer)) and not isinstance(v, bool) and v >= 1 for v in values):
        raise ValueError(f"smax_values must be positive whole numbers of steps, got {smax_values!r}")
    if not isinstance(runs, (int, np.integer)) or runs < 1:
        raise ValueError(f"runs must be a positive whole number, got {runs!r}")
    by_smax = [a10_jobs(team_sizes=(robots,), ranges_m=(rho_m,), runs=runs, smax=s, resolution=resolution)
               for s in values]
    return [j for k in range(runs) for jobs in by_smax for j in jobs if j["run"] == k]


def a10_smax_rows(df, robots: int = 7, rho_m: float = 3.0) -> list[dict]:
    """One record per ``s_max`` present in ``df``: paired runs, per strategy (mean, CI half-width, sd)
    of ``L`` and the mean decision time per run, the best strategy, MTSP vs Hungarian's mark."""
    sub = df[(df.study == "a10") & (df.robots == robots) & (df.rho_m == rho_m) & (df.status == "FEASIBLE")]
    out = []
    for smax in sorted(int(s) for s in sub.smax.unique()):
        cut = sub[sub.smax == smax]
        piv = cut.pivot_table(index="run", columns="strategy", values="L_m").reindex(columns=list(TEAM_STRATEGIES))
        piv = piv.dropna()
        rec = dict(smax=smax, runs=len(piv), load=float(cut.load1.mean()) if "load1" in cut else float("nan"))
        if len(piv) >= 2:
            dec = cut[cut.run.isin(piv.index)].groupby("strategy").decision_s.mean()
            rec["stats"] = {s: (*confidence_interval(piv[s]), float(piv[s].std(ddof=1))) for s in TEAM_STRATEGIES}
            rec["decision_s"] = {s: float(dec.get(s, np.nan)) for s in TEAM_STRATEGIES}
            rec["best"] = min(TEAM_STRATEGIES, key=lambda s: rec["stats"][s][0])
            rec["mtsp_vs_hungarian"] = sign_test(piv["mtsp"], piv["hungarian"])
        out.append(rec)
    return out


def a10_smax_table(df, protocol_runs: int = 20) -> str:
    """Markdown: per ``s_max``, ``L`` mean ± CI (sd) per strategy, decision seconds per run, the best
    strategy and MTSP vs Hungarian (A10's Fig. 3 gives curves only, so there is no number beside ours)."""
    head = " | ".join(f"{s} L ± CI (sd)" for s in TEAM_STRATEGIES)
    dec = " / ".join(s[0].upper() for s in TEAM_STRATEGIES)
    lines = [f"| s_max (steps) | s_max (m) | runs | {head} | decision s per run ({dec}) | load | best | MTSP vs H (p) |",
             "|---|---|---|" + "---|" * len(TEAM_STRATEGIES) + "---|---|---|---|"]
    for r in a10_smax_rows(df):
        if "stats" not in r:
            lines.append(f"| {r['smax']} | {0.25 * r['smax']:.2f} | {r['runs']} |" + " — |" * (len(TEAM_STRATEGIES) + 4))
            continue
        cells = " | ".join(f"{mu:.1f} ± {h:.1f} ({sd:.1f})" for mu, h, sd in r["stats"].values())
        times = " / ".join(f"{v:.1f}" for v in r["decision_s"].values())
        mark, p = r["mtsp_vs_hungarian"]
        runs = f"{r['runs']}" + ("" if r["runs"] >= protocol_runs else f" of {protocol_runs}")
        lines.append(f"| {r['smax']} | {0.25 * r['smax']:.2f} | {runs} | {cells} | {times} | {r['load']:.1f} | {r['best']} | "
                     f"{mark} ({p:.1e}) |")
    return "\n".join(lines)


def a10_smax_claims(df) -> str:
    """Markdown list: the study's two claims against our rows, each with its verdict."""
    from scipy import stats

    rows = [r for r in a10_smax_rows(df) if "stats" in r]
    if len(rows) < 2:
        return "- fewer than two s_max values have runs: nothing to compare"
    smax = np.array([r["smax"] for r in rows])
    lines = [f"- s_max values measured: {', '.join(map(str, smax))} steps of 0.25 m "
             f"({len(rows)} values; A10 used 17, not listed in its text); runs per value "
             f"{min(r['runs'] for r in rows)}–{max(r['runs'] for r in rows)}."]
    trend = []
    for s in TEAM_STRATEGIES:
        means = np.array([r["stats"][s][0] for r in rows])
        rho, p = stats.spearmanr(smax, means)
        trend.append((s, float(rho), float(p), means[0], means[-1]))
    up = [t for t in trend if t[1] > 0 and t[2] < 0.05]
    lines.append("- Claim 1 (a smaller s_max generally gives a shorter L): Spearman correlation of mean L with s_max "
                 + "; ".join(f"{s} ρ = {rho:+.2f} (p = {p:.2g}; {lo:.1f} m at s_max = {smax[0]}, {hi:.1f} m at "
                             f"{smax[-1]})" for s, rho, p, lo, hi in trend)
                 + f" — {'holds' if len(up) == len(trend) else ('holds for ' + ', '.join(t[0] for t in up) if up else 'does not hold')}"
                 + f" ({len(up)} of {len(trend)} strategies significantly increasing at 5 %).")
    best = [r for r in rows if r["best"] == "mtsp"]
    sig = [r for r in rows if r["mtsp_vs_hungarian"][0] == "+"]
    elsewhere = ", ".join(f"{r['best']} at {r['smax']}" for r in rows if r["best"] != "mtsp")
    lines.append(f"- Claim 2 (MTSP best for every s_max): MTSP has the shortest mean L at {len(best)} of {len(rows)} "
                 f"values and is significantly shorter than Hungarian (p < 0.001) at {len(sig)} of {len(rows)} — "
                 f"{'holds' if len(best) == len(rows) else 'does not hold'} on the means"
                 + ("" if len(best) == len(rows) else f" (best elsewhere: {elsewhere})") + ".")
    return "\n".join(lines)
