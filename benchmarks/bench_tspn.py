"""TSP with neighbourhoods benchmark (issue 7, item 8): seconds and gaps of every method.

Five markdown tables, written to ``benchmarks/results/tspn.md``:

* **small**: random disk and box instances (obstacle-free, n = 6..10): every heuristic's gap to the
  exact optimum of ``"bnb"`` (the anchor, measured in the same run) and its time ratio to ``bnb``;
* **cetsp**: Mennell's close-enough TSP files (``../shared/instances/cetsp``): ``"bnb"`` with a time
  limit gives the best proven lower bound; every method's gap is against that bound (an upper bound
  on its true gap) — SOM rules, A4's centroid-TSP + touring reference, sampled GTSP by LKH with and
  without the touring polish;
* **potholes**: convex goals in the thesis's potholes map: the sampled GTSP on geodesic distances
  against the obstacle-free optimum (a proven lower bound);
* **a4**: A4's comparison (digest_003.md §5, Tables 2–4) on potholes problems built as A4 describes
  (:func:`formulations.tspn.a4_goals`, n = 9–21, 35 with ``--large``, d = 2 m): A4's three SOM rules
  over 100 runs each as A4 (A3's rule over 20; PDM, PDB and A4's ``p_L%`` against A4's reference
  ``"reference"``, seconds), the reference, ``"gtsp-lkh"`` in the map, and the proven lower bound of
  ``"bnb"`` on the same regions without obstacles; beside it A4 Tables 2 and 4's numbers for
  potholes_2-A; then A4 Table 3's two claims per problem (each rule shorter than the previous, each
  slower than the previous), each by a one-sided rank-sum test reported as passed or failed at A4's
  threshold p < 0.001.  An analogue, not a reproduction: A4's goal files are not published, so our
  goals (and ``L_ref``) differ.  (The GTSPLIB check lives in ``benchmarks/bench_gtsp.py``.)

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

from formulations.tspn.model import TSPN
from formulations.common.regions import Disk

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


def uptime_load() -> str:
    """The 1, 5 and 15 minute load averages, as `uptime` prints them."""
    import os

    return ", ".join(f"{x:.2f}" for x in os.getloadavg())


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
        p = TSPN.from_cetsp(read_cetsp(folder / f"{name}.cetsp"))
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
            elif m == "gtsp-lkh":
                lkh, t_lkh = timed(p, m, seed=1, resolution=1.5)
                cells.append(f"{pct(lkh.objective, bound):.2f} {t_lkh:.2f}s")
            elif m == "gtsp-lkh+touring":  # the LKH tour's order polished by the touring SOCP
                r, t = timed(p, "touring", order=list(lkh.solution.order))
                best = min(r.objective, lkh.objective)
                cells.append(f"{pct(best, bound):.2f} {t_lkh + t:.2f}s")
            else:
                r, t = timed(p, m)
                cells.append(f"{pct(r.objective, bound):.2f} {t:.2f}s")
        out.append(f"| {name} | {p.n} | {bound:.3f} | {b.objective:.3f} ({b.status.name}, {tb:.0f}s) | "
                   + " | ".join(cells) + " |")
        print(f"cetsp {name}: bound {bound:.3f}", file=sys.stderr)
    return "\n".join(out)


def potholes_table(quick: bool) -> str:
    from formulations.geometry.polygon_map import PolygonMap
    from formulations.tspn.examples import random_regions_in_map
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


A4_PROBLEMS = [  # (name, n, d, seed of a4_goals); potholes_2-A is formulations.tspn.a4_potholes_2a
    ("potholes_2-9", 9, 2.0, 1),
    ("potholes_2-A", 13, 2.0, 2),
    ("potholes_2-21", 21, 2.0, 3),
]
A4_LARGE = [("potholes_2-35", 35, 2.0, 4)]   # with --large
A4_RULES = ["som-interior", "som-attraction", "som-alternate"]
SOM_RULES = A4_RULES + ["som-polygonal"]
#: A4's protocol: 100 trials per SOM rule and problem; its tests' threshold (digest_003.md §5)
A4_RUNS, A4_ALPHA = 100, 0.001
#: A3's rule is not part of A4's protocol: fewer runs (said in the table)
A3_RUNS = 20
#: A4 Table 2 (digest_003.md §5), potholes_2-A: L_ref and (PDM, PDB, T_a ms) per rule; Table 4's p_L%
A4_TABLE2 = {"L_ref": 68.4, "som-interior": (7.58, 4.57, 18), "som-attraction": (3.12, 0.91, 23),
             "som-alternate": (3.01, 0.53, 29)}
A4_TABLE4_PL = {"som-interior": 6.5, "som-attraction": 2.0, "som-alternate": 1.9}


def approximation_factor(lengths, L_ref, alpha=A4_ALPHA, step=0.1, max_steps=2000):
    """A4's ``p_L%``: move ``L_ref`` by ``step`` percent at a time (up when the mean is above it,
    down when below) until the one-sample Wilcoxon signed-rank test of ``lengths`` against it no
    longer rejects H0 at ``alpha`` (two-sided); None when the lengths are all equal to it."""
    from scipy.stats import wilcoxon

    L = np.asarray(lengths, dtype=float)
    sign = 1.0 if L.mean() >= L_ref else -1.0
    for k in range(max_steps):
        ref = L_ref * (1 + sign * k * step / 100)
        diff = L - ref
        if not np.any(diff):
            return sign * k * step
        if wilcoxon(diff).pvalue >= alpha:
            return sign * k * step
    return None


def one_sided(x, y):
    """Mann–Whitney (Wilcoxon rank-sum) p-value for "x is smaller than y" (independent runs)."""
    from scipy.stats import mannwhitneyu

    return float(mannwhitneyu(x, y, alternative="less").pvalue)


def a4_map():
    from formulations.geometry.polygon_map import PolygonMap
    from instances import shared_instances_dir

    d = shared_instances_dir()
    return None if d is None else PolygonMap.read(d / "polygon_maps" / "potholes.txt")


def a4_measure(m, name, n, diam, gseed, runs: dict, bnb_limit: float, state_path=None) -> dict:
    """One A4 problem: the bound, the reference, LKH, and the SOM rules' runs (interleaved seed by
    seed, so a change of load hits every rule alike).  With ``state_path`` the state is written
    as JSON after every seed, so a run cut short keeps the seeds it finished."""
    import json

    from formulations.geometry.structures import border_samples
    from formulations.tspn.examples import a4_goals

    p = TSPN(map=m, regions=a4_goals(m, n, diameter=diam, seed=gseed))
    lb = TSPN(regions=p.regions).solve("bnb", time_limit=bnb_limit)
    bound = lb.bound
    ref, t_ref = timed(p, "reference")
    lk, t_lk = timed(p, "gtsp-lkh", resolution=0.5, seed=1)
    state = {"name": name, "n": n, "n_p": sum(len(border_samples(r, 0.1, m)) for r in p.regions),
             "bound": bound, "bound_status": lb.status.name, "L_ref": ref.objective, "t_ref": t_ref,
             "lkh": lk.objective, "t_lkh": t_lk, "bnb_limit": bnb_limit, "load_start": uptime_load(),
             "date": time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime()),
             "got": {rule: [[], [], []] for rule in SOM_RULES}}
    got = state["got"]
    for seed in range(max(runs.values())):
        for rule in SOM_RULES:
            if seed >= runs[rule]:
                continue
            c0 = time.process_time()
            r, t = timed(p, rule, seed=seed)
            assert r.verdict.feasible and r.objective >= bound * (1 - 1e-9), (rule, r.objective, bound)
            for lst, x in zip(got[rule], (r.objective, t, time.process_time() - c0)):
                lst.append(x)
        state["load_end"] = uptime_load()
        if state_path is not None:
            Path(state_path).write_text(json.dumps(state))
    print(f"a4 {name}: bound {bound:.2f} ref {ref.objective:.2f} lkh {lk.objective:.2f}", file=sys.stderr)
    return state


def a4_tables(quick: bool, large: bool = False) -> str:
    """A4's comparison (Tables 2–4 protocol) on potholes problems built as A4 describes."""
    m = a4_map()
    if m is None:
        return "### A4 on potholes\n\n(skipped: ../shared/instances absent)"
    problems = A4_PROBLEMS[:2] if quick else A4_PROBLEMS + (A4_LARGE if large else [])
    runs = {r: (3 if quick else A4_RUNS) for r in A4_RULES}
    runs["som-polygonal"] = 3 if quick else A3_RUNS
    bnb_limit = 5 if quick else 20
    return a4_format([a4_measure(m, *prob, runs, bnb_limit) for prob in problems])


def a4_format(states: list[dict]) -> str:
    """The A4 tables from the states of :func:`a4_measure` (the runs each holds)."""
    rows, order_rows = [], []
    for st in states:
        name, n, n_p, bound, L_ref = st["name"], st["n"], st["n_p"], st["bound"], st["L_ref"]
        got = st["got"]
        cells, lengths, times, cpu = [], {}, {}, {}
        for rule in SOM_RULES:
            objs, ts, cs = got[rule]
            lengths[rule], times[rule], cpu[rule] = np.array(objs), np.array(ts), np.array(cs)
            pdm = 100 * (np.mean(objs) - L_ref) / L_ref
            pdb = 100 * (np.min(objs) - L_ref) / L_ref
            pl = approximation_factor(objs, L_ref)
            cells.append(f"{pdm:.2f} | {pdb:.2f} | {'–' if pl is None else f'{pl + 0.0:.1f}'} | "
                         f"{pct(np.min(objs), bound):.1f} | {np.mean(ts):.2f}")
        runs_txt = "/".join(str(len(got[r][0])) for r in SOM_RULES)
        rows.append(f"| {name} | {n} | {n_p} | {runs_txt} | {bound:.2f} ({st['bound_status'][:4]}) | {L_ref:.2f} "
                    f"({pct(L_ref, bound):.1f}) | {st['t_ref']:.2f} | " + " | ".join(cells)
                    + f" | {st['lkh']:.2f} ({pct(st['lkh'], bound):.1f}) | {st['t_lkh']:.1f} |")
        L, T = lengths, times
        p_len = (one_sided(L["som-attraction"], L["som-interior"]), one_sided(L["som-alternate"], L["som-attraction"]))
        C = cpu  # CPU seconds of the process: far less sensitive to the shared machine's load than wall time
        p_time = (one_sided(C["som-interior"], C["som-attraction"]), one_sided(C["som-attraction"], C["som-alternate"]))
        ok_len = [q < A4_ALPHA for q in p_len]
        ok_time = [q < A4_ALPHA for q in p_time]
        word = lambda ok: "passed" if ok else "failed"  # noqa: E731
        claims = ("attraction shorter", "alternate shorter", "attraction slower", "alternate slower")
        failed = [c for c, ok in zip(claims, ok_len + ok_time) if not ok]
        verdict = ("holds (analogue: our goals)" if not failed else
                   f"not reproduced ({len(failed)} of 4 fail: {', '.join(failed)})")
        order_rows.append(f"| {name} | {L['som-interior'].mean():.2f} | {L['som-attraction'].mean():.2f} | "
                          f"{L['som-alternate'].mean():.2f} | {p_len[0]:.2g} ({word(ok_len[0])}) | "
                          f"{p_len[1]:.2g} ({word(ok_len[1])}) | {C['som-interior'].mean():.3f} | "
                          f"{C['som-attraction'].mean():.3f} | {C['som-alternate'].mean():.3f} | "
                          f"{p_time[0]:.2g} ({word(ok_time[0])}) | {p_time[1]:.2g} ({word(ok_time[1])}) | "
                          f"{verdict} | {L['som-polygonal'].mean():.2f} | {C['som-polygonal'].mean():.3f} |")
    t2 = A4_TABLE2
    thesis = (f"| potholes_2-A, A4 Tables 2 and 4 (thesis's goals) | 13 | 644 | 100/100/100/– | – | {t2['L_ref']} | 0.51 | "
              + " | ".join(f"{t2[r][0]} | {t2[r][1]} | {A4_TABLE4_PL[r]} | – | {t2[r][2] / 1000:.3f}" for r in A4_RULES)
              + " | – | – | – | – | – | – | – |")
    head = ["### A4 on potholes: A4's three SOM rules and A3's against the reference (A4 Tables 2–4 protocol)", "",
            "Verdict: **analogue** of A4 Tables 2–4 (differs in the goals: A4's goal files are not published, "
            "ours are built as A4 describes; so `L_ref` of our potholes_2-A is "
            "its own, not A4's 68.4 m; the times are Python on a shared machine, A4's C++ adaptation only).  "
            f"Problems: `a4_goals` (convex goals of diameter < d = 2 m from the convex "
            f"cover set of a triangular mesh of the potholes map; `potholes_2-A` = `a4_potholes_2a`, the same "
            f"map, n = 13 and d as A4's potholes_2-A, other goals).  "
            f"`L_ref`: A4's reference (optimal geodesic centroid TSP by `highs-bc`, border samples every "
            f"ρ = 0.1 m, refinement with ε = 0; `n_p` samples).  `runs` = runs per rule (interior / attraction / "
            f"alternate / A3) actually done, seeds 0, 1, ...; A4's protocol is {A4_RUNS} (A3's rule, not in A4: "
            f"{A3_RUNS} planned); "
            "PDM = (mean L − L_ref)/L_ref, PDB = (min L − L_ref)/L_ref in %; `p_L%` = A4's estimated "
            f"approximation factor (L_ref moved in 0.1 % steps until the one-sample Wilcoxon signed-rank "
            f"test no longer rejects at p < {A4_ALPHA}); `gap` = best SOM length's "
            "gap to the proven lower bound.  Lower bound: `bnb` (exact touring-SOCP branch-and-bound) on "
            f"the same regions without obstacles ({states[0]['bnb_limit'] if states else '-'} s limit; OPTI = solved, FEAS = its proven "
            "bound at the limit); geodesics are never shorter, so it bounds the map problem.  Every length "
            "in brackets is its gap to that bound in %.  `gtsp-lkh`: boundary samples every 0.5 m on exact "
            "geodesics.  `s` = mean wall seconds per solve call (A4's `T_a` counts adaptation only, in C++ on an i7; "
            "the Table 3 section below compares CPU seconds).", "",
            "| problem | n | n_p | runs | lower bound | L_ref (gap %) | ref s | interior PDM | PDB | p_L% | gap % | s | "
            "attraction PDM | PDB | p_L% | gap % | s | alternate PDM | PDB | p_L% | gap % | s | "
            "A3 polygonal PDM | PDB | p_L% | gap % | s | gtsp-lkh (gap %) | s |",
            "|" + "---|" * 29]
    order = ["", "#### A4 Table 3's claims: each rule gives shorter paths and takes longer than the previous", "",
             "A4 Table 3 reports, on all 10 of its problems, attraction shorter than goal interior and alternate "
             "goal shorter than attraction (\"+\"), and each slower than the previous (\"−\"), by Wilcoxon "
             f"tests at p < {A4_ALPHA} over 100 trials.  Here: one-sided Mann–Whitney (Wilcoxon rank-sum, the "
             f"runs are independent) p-values over the runs above, **passed** when p < {A4_ALPHA}; lengths in m, "
             "times = mean CPU seconds of the process per call (the rules run interleaved, seed by seed; CPU "
             "time, not wall time, because the machine is shared: load in the footer).  A3's rule beside them "
             "(not in A4).", "",
             "| problem | interior L | attraction L | alternate L | p (attr shorter than int) | "
             "p (alt shorter than attr) | interior CPU s | attraction CPU s | alternate CPU s | p (attr slower than int) | "
             "p (alt slower than attr) | verdict vs A4 Table 3 | A3 polygonal L | A3 CPU s |",
             "|" + "---|" * 14]
    return "\n".join(head + rows + [thesis] + order + order_rows)


def _footer(text: str) -> str:
    """The full run's footer ("Total ... s wall clock ..."), also when an earlier assembly quoted it."""
    import re

    found = re.findall(r"Total \d+ s wall clock[^\n]*?(?:\.(?= |$)|$)", text, flags=re.M)
    return found[-1] if found else "(none)"


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a small run")
    ap.add_argument("--large", action="store_true", help="add the n = 35 potholes problem (about 3 minutes)")
    ap.add_argument("--a4-problem", help="measure only this A4 problem (e.g. potholes_2-A) into --state")
    ap.add_argument("--runs", type=int, default=A4_RUNS, help="runs per A4 rule with --a4-problem")
    ap.add_argument("--state", help="JSON state file of --a4-problem, rewritten after every seed")
    ap.add_argument("--a4-assemble", nargs="+", help="replace the A4 section of the results file from these states")
    args = ap.parse_args(argv)
    if args.a4_problem:
        prob = next(x for x in A4_PROBLEMS + A4_LARGE if x[0] == args.a4_problem)
        runs = {r: args.runs for r in A4_RULES}
        runs["som-polygonal"] = min(args.runs, A3_RUNS)
        a4_measure(a4_map(), *prob, runs, 20, state_path=args.state)
        return
    if args.a4_assemble:
        import json

        states = [json.loads(Path(f).read_text()) for f in args.a4_assemble]
        text = RESULTS.read_text()
        head, _, _ = text.partition("### A4 on potholes")
        dates = sorted(st["date"] for st in states)
        loads = "; ".join(f"{st['name']} {st['load_start']} -> {st['load_end']}" for st in states)
        short = [st["name"] for st in states if len(st["got"][A4_RULES[0]][0]) < A4_RUNS]
        stopped = f", {', '.join(short)} stopped where the deadline fell (the `runs` column)" if short else \
            f", every problem at A4's {A4_RUNS} runs per rule"
        RESULTS.write_text(head + a4_format(states) + "\n\n"
                           f"A4 section: run {dates[0]} .. {dates[-1]}, one process per problem under `nice -n 10` on the "
                           f"shared 2-core machine{stopped}; load averages "
                           f"(1, 5, 15 min) at the start and end per problem: {loads}.  The sections above it come from "
                           f"the earlier full run whose footer was: {_footer(text)}\n")
        print(RESULTS.read_text())
        return
    t0, c0 = time.perf_counter(), time.process_time()
    start, load0 = time.time(), uptime_load()
    kind = "quick" if args.quick else "full" + (", --large" if args.large else "")
    parts = [f"## TSP with neighbourhoods ({kind} run)", "",
             small_table(args.quick), "", cetsp_table(args.quick), "", potholes_table(args.quick), "",
             a4_tables(args.quick, args.large)]
    parts += ["", f"Total {time.perf_counter() - t0:.0f} s wall clock ({time.process_time() - c0:.0f} s CPU) on the "
                  f"shared 2-core machine, run {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime(start))}, under "
                  f"`nice -n 10`; load averages (1, 5, 15 min) at the start {load0}, at the end {uptime_load()}."]
    text = "\n".join(parts) + "\n"
    print(text)
    RESULTS.parent.mkdir(exist_ok=True)
    RESULTS.write_text(text)


if __name__ == "__main__":
    main()
