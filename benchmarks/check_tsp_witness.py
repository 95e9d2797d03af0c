"""Every cut, fixing, prune and node bound of ``highs-bc``'s sparse branch-and-cut checked against a known
optimal tour (the *witness*): a diagnostic for wrong proofs (issue 19; benchmarks/results/tsp.md,
section ``witness``).

The search starts from the witness worsened by its cheapest 2-opt move (a tour ``delta`` above the
optimum), so the tree has to find the optimum itself, and while it runs the script wraps four steps of
:mod:`solvers.backends._tour_bc` and :mod:`solvers.backends._tour_lp` with checks:

* ``cut``: a cut added to the LP must hold for the witness (rows :math:`\\sum_i w_i x(E(S_i)) \\le b`);
* ``fixed-out`` / ``edge-deleted``: reduced-cost fixing must not bound a witness edge at 0 nor leave it
  out of the LP (the start is worse than the witness, so the witness is a strictly better tour);
* ``bound``: at a tree node whose box holds the witness, the Lagrangian bound that prunes
  (``CutLP.column_bound``) and the LP's value must not exceed the witness's length;
* ``node-infeasible`` / ``node-pruned``: a node whose box holds the witness must not be called
  infeasible, nor pruned while the cutoff is above the witness's length.

A violation names the step and its numbers; the table counts them per instance (0 everywhere means no
step of these runs excluded the optimum).  Instances with fixed edges are skipped.  The witness is
TSPLIB's ``.opt.tour`` when it has the known length, else a tour proven by ``highs-bc`` first.

Usage: ``python benchmarks/check_tsp_witness.py [--max-n 400] [--only a,b] [--time-limit 60]``; it
writes the ``witness`` section of ``benchmarks/results/tsp.md`` (``--section`` to change it).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from bench_tsp import load, write_section  # noqa: E402
from instances.tsplib import read_tsplib, tsplib_instances  # noqa: E402
from instances.tsplib.parser import read_tour  # noqa: E402
from solvers import Status, solve  # noqa: E402
from solvers.backends import _tour_bc as bc  # noqa: E402
from solvers.backends._tour_lp import CutLP  # noqa: E402

WITNESS: dict = {}  # "tour", "length"; empty while no check runs
VIOLATIONS: list = []


def _violation(kind, **numbers):
    VIOLATIONS.append(kind)
    print("VIOLATION", kind, numbers, file=sys.stderr, flush=True)


def _witness_columns(lp) -> np.ndarray:
    t = WITNESS["tour"]
    a, b = np.minimum(t, np.roll(t, -1)), np.maximum(t, np.roll(t, -1))
    return lp.col[a, b]


def _in_box(lp, cols, lo, hi) -> bool:
    w = np.zeros(lp.u.size)
    w[cols] = 1.0
    return bool(np.all(lo <= w + 1e-9) and np.all(w <= hi + 1e-9))


def _install_checks() -> None:
    add_cuts, fix_out, column_bound, cut_loop = CutLP.add_cuts, CutLP.fix_out, CutLP.column_bound, bc.cut_loop

    def checked_add_cuts(self, cuts):
        if WITNESS:
            t = WITNESS["tour"]
            a, b = t, np.roll(t, -1)
            for c in cuts:
                lhs = 0.0
                for S, w in zip(c.sets, c.weights):
                    m = np.zeros(self.N, dtype=bool)
                    m[S] = True
                    lhs += w * np.count_nonzero(m[a] & m[b])
                if lhs > c.rhs + 1e-7:
                    _violation("cut", family=c.family, lhs=lhs, rhs=c.rhs, sets=len(c.sets))
        return add_cuts(self, cuts)

    def checked_fix_out(self, cols):
        if WITNESS:
            wc = _witness_columns(self)
            if (wc < 0).any():
                _violation("edge-deleted", edges=int((wc < 0).sum()))
            hit = np.intersect1d(np.asarray(cols), wc[wc >= 0])
            if hit.size:
                _violation("fixed-out", edges=int(hit.size))
        return fix_out(self, cols)

    def checked_column_bound(self, lo, hi, R=None):
        value = column_bound(self, lo, hi, R)
        if WITNESS:
            wc = _witness_columns(self)
            if (wc >= 0).all() and _in_box(self, wc, lo, hi):
                WITNESS["nodes_in_box"] += 1
                obj = self.objective()
                WITNESS["lp_minus_bound"] = max(WITNESS["lp_minus_bound"], obj - value)
                if value > WITNESS["length"] + 1e-6 or obj > WITNESS["length"] + 1e-6:
                    _violation("bound", lagrangian=value, lp=obj, witness=WITNESS["length"])
        return value

    def checked_cut_loop(lp, remaining, order, cutoff=np.inf, **kw):
        state, x, obj = cut_loop(lp, remaining, order, cutoff, **kw)
        if WITNESS and state in ("infeasible", "pruned") and (state == "infeasible" or cutoff > WITNESS["length"]):
            wc = _witness_columns(lp)
            if (wc >= 0).all():
                L = lp.h.getLp()
                if _in_box(lp, wc, np.asarray(L.col_lower_), np.asarray(L.col_upper_)):
                    _violation("node-" + state, lp=obj, witness=WITNESS["length"])
        return state, x, obj

    CutLP.add_cuts, CutLP.fix_out, CutLP.column_bound = checked_add_cuts, checked_fix_out, checked_column_bound
    bc.cut_loop = checked_cut_loop


def worsened(tour, D):
    """The tour after its cheapest 2-opt move that makes it longer, and by how much."""
    t = np.asarray(tour)
    n = t.size
    a, b = t, np.roll(t, -1)
    dab = D[a, b]
    delta = D[a][:, a] + D[b][:, b] - dab[:, None] - dab[None, :]
    i, j = np.triu_indices(n, 2)
    d = delta[i, j]
    ok = (d > 0) & ~((i == 0) & (j == n - 1))
    k = np.flatnonzero(ok)[np.argmin(d[ok])]
    i, j = i[k], j[k]
    return np.concatenate([t[:i + 1], t[i + 1:j + 1][::-1], t[j + 1:]]), float(d[k])


def witness_tour(inst, path: Path, limit: float):
    """TSPLIB's optimal tour file when it has the known length, else a tour ``highs-bc`` proves within
    ``limit`` seconds."""
    opt = inst.optimal_tour_length
    tour_file = path.with_suffix(".opt.tour")
    if tour_file.exists():
        t = read_tour(tour_file, inst.n)
        if inst.tour_length(t) == opt:
            return np.asarray(t), "opt.tour"
    r = solve(inst.to_tour_problem(), "highs-bc", time_limit=limit, seed=0)
    if r.status is Status.OPTIMAL and inst.tour_length(r.solution) == opt:
        return np.asarray(r.solution), "highs-bc"
    return None, None


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--max-n", type=int, default=400)
    ap.add_argument("--only", default="", help="comma-separated instance names")
    ap.add_argument("--time-limit", type=float, default=60.0, help="seconds per checked run")
    ap.add_argument("--witness-limit", type=float, default=120.0,
                    help="seconds for the proof of a witness where TSPLIB has no optimal tour")
    ap.add_argument("--section", default="witness")
    ap.add_argument("--output", type=Path, default=Path(__file__).resolve().parent / "results" / "tsp.md")
    args = ap.parse_args(argv)
    files = tsplib_instances(max_n=args.max_n)
    if args.only:
        keep = set(args.only.split(","))
        files = [p for p in files if p.stem in keep]
    if not files:
        sys.exit("../shared/instances/tsplib is absent or no instance matches: nothing to check")
    _install_checks()
    rows = []
    for p in files:
        inst = read_tsplib(p)
        if inst.fixed_edges or inst.optimal_tour_length is None:
            continue
        WITNESS.clear()
        tour, source = witness_tour(inst, p, args.witness_limit)
        if tour is None:
            rows.append(f"| {inst.key} | {inst.n} | — | no proven witness | | | | | | | | {load()} |")
            continue
        D = inst.distance_matrix().astype(float)
        C = D.copy()
        np.fill_diagonal(C, np.inf)
        start, delta = worsened(tour, D)
        VIOLATIONS.clear()
        WITNESS.update(tour=tour, length=float(inst.optimal_tour_length), nodes_in_box=0, lp_minus_bound=0.0)
        ld = load()
        t0 = time.perf_counter()
        end = t0 + args.time_limit
        status, order, bound, m = bc.sparse_branch_and_cut(C, [], True, start, lambda: end - time.perf_counter(), 1,
                                                           0, {})
        secs = time.perf_counter() - t0
        length = inst.tour_length(order)
        wrong = status == "optimal" and length > inst.optimal_tour_length
        kinds = ", ".join(f"{k} {VIOLATIONS.count(k)}" for k in sorted(set(VIOLATIONS))) or "0"
        rows.append(f"| {inst.key} | {inst.n} | {source} | +{delta:.0f} | {status}{' (WRONG)' if wrong else ''} | "
                    f"{length} | {m.get('nodes', 0)} | {WITNESS['nodes_in_box']} | {WITNESS['lp_minus_bound']:.1e} | "
                    f"{kinds} | {secs:.1f} | {ld} |")
        print(rows[-1], file=sys.stderr, flush=True)
        WITNESS.clear()
    head = ["| instance | n | witness | start above it | status | length | nodes | nodes holding the witness | "
            "max LP value - Lagrangian bound there | violations | s | load |", "|" + "---|" * 12]
    body = (f"## Witness check: every cut, fixing, prune and node bound against an optimal tour "
            f"(`benchmarks/check_tsp_witness.py`, limit {args.time_limit:g} s, {time.strftime('%Y-%m-%d %H:%M')} UTC)"
            "\n\n" + "\n".join(head + rows) + "\n")
    write_section(args.output, args.section, body)
    print(body)


if __name__ == "__main__":
    os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")
    main()
