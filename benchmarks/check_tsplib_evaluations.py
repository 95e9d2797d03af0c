"""One TSPLIB EUC_2D instance under several evaluations of its distance formula (issue 19, session 12).

TSPLIB's ``nint(sqrt(dx² + dy²))`` is exact only in exact arithmetic; where two nodes lie exactly a
half-integer apart, the rounding errors of a floating-point evaluation decide the integer (TSPLIB's FAQ:
"distance evaluations may slightly differ on different machines").  This script builds the matrix of
each evaluation:

* ``double``: this reader's (:func:`instances.tsplib.tsplib_distances`, Concorde's ``euclid_edgelen``);
* ``x87``: the difference, squares, sum and root in 80-bit extended precision (numpy's ``longdouble``
  on x86-64 Linux);
* ``float32``: single-precision coordinates and arithmetic;
* ``exact``: integer arithmetic on the coordinates scaled to integers (their decimals read exactly).

and prints one markdown row per evaluation: the pairs that differ from ``double``, the length of a given
tour under it (``--tour``: a TSPLIB ``.tour`` or a ``.npy`` order, e.g. a ``highs-bc`` proof on the
double matrix), and with ``--solve`` ``highs-bc``'s answer on that matrix (status, length, bound,
seconds, nodes) with the returned tour's double-precision length.

Usage: ``python benchmarks/check_tsplib_evaluations.py [--instance d657] [--solve float32,x87]
[--time-limit 1800] [--tour order.npy]``; without ``--tour`` the reference tour is one LKH run (seed 1)
on the double matrix.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np

from instances.tsplib import read_exact_coordinates, read_tour, read_tsplib, tsplib_instances
from solvers import TourProblem, solve

EVALUATIONS = ("double", "x87", "float32", "exact")


def scaled_squares(inst):
    """``(S, scale)``: the squared distances times ``scale**2`` as exact int64 (``scale = 10**k``, the
    coordinates' decimals; :func:`instances.tsplib.read_exact_coordinates`)."""
    X, scale = read_exact_coordinates(inst.path)
    return ((X[:, None] - X[None]) ** 2).sum(-1), scale


def matrix(inst, evaluation: str) -> np.ndarray:
    """The int64 distance matrix of ``inst`` under ``evaluation`` (one of :data:`EVALUATIONS`)."""
    P = np.asarray(inst.coordinates, dtype=float)
    if evaluation == "double":
        return inst.distance_matrix().astype(np.int64)
    if evaluation in ("x87", "float32"):
        Q = P.astype(np.longdouble if evaluation == "x87" else np.float32)
        half = Q.dtype.type(0.5)
        return np.floor(np.sqrt(((Q[:, None] - Q[None]) ** 2).sum(-1)) + half).astype(np.int64)
    if evaluation == "exact":
        S, scale = scaled_squares(inst)  # (scale d)^2, exact
        # nint(d) = the largest m with (m - 1/2)^2 <= d^2, i.e. ((2m - 1) 10^k)^2 <= 4 S
        m = np.floor(np.sqrt(S.astype(float)) / scale + 0.5).astype(np.int64)
        for _ in range(3):  # mend the float guess on both sides, in integers
            m = np.where(((2 * m - 1) * scale) ** 2 > 4 * S, m - 1, m)
            m = np.where(((2 * m + 1) * scale) ** 2 <= 4 * S, m + 1, m)
        np.fill_diagonal(m, 0)
        return m
    raise ValueError(f"evaluation must be one of {EVALUATIONS}, got {evaluation!r}")


def length(D: np.ndarray, order) -> int:
    o = np.asarray(order)
    return int(D[o, np.roll(o, -1)].sum())


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--instance", default="d657")
    ap.add_argument("--solve", default="", help="evaluations to run highs-bc on, comma-separated")
    ap.add_argument("--time-limit", type=float, default=1800.0)
    ap.add_argument("--tour", default=None, help="a TSPLIB .tour or a .npy node order (default: one LKH run)")
    args = ap.parse_args(argv)
    files = [p for p in tsplib_instances() if p.name.split(".")[0] == args.instance]
    if not files:
        print(f"no shared TSPLIB instance named {args.instance!r} (is ../shared/instances there?)", file=sys.stderr)
        return 2
    inst = read_tsplib(files[0])
    if inst.edge_weight_type != "EUC_2D":
        print(f"{inst.key} is {inst.edge_weight_type}; this check is for EUC_2D", file=sys.stderr)
        return 2
    solve_for = [e for e in args.solve.split(",") if e]
    for e in solve_for:
        if e not in EVALUATIONS:
            print(f"--solve: unknown evaluation {e!r}; known: {', '.join(EVALUATIONS)}", file=sys.stderr)
            return 2
    mats = {e: matrix(inst, e) for e in EVALUATIONS}
    double = mats["double"]
    if args.tour:
        t = Path(args.tour)
        tour = np.asarray(read_tour(t, inst.n)) if t.suffix == ".tour" else np.load(t)
        source = t.name
        if sorted(np.asarray(tour).tolist()) != list(range(inst.n)):
            print(f"--tour {t}: not an order of the {inst.n} nodes of {inst.key}", file=sys.stderr)
            return 2
    else:
        tour, source = np.asarray(solve(inst.to_tour_problem(), "lkh", seed=1, runs=1).solution), "LKH, seed 1"
    iu = np.triu_indices(inst.n, 1)
    S, scale = scaled_squares(inst)
    S = S[iu]
    r = np.rint(np.sqrt(4.0 * S) / scale).astype(np.int64)  # 2d: an odd integer when d is a half-integer
    half = int((((r * scale) ** 2 == 4 * S) & (r % 2 == 1)).sum())
    print(f"## {inst.key}: the distance formula under four evaluations (TSPLIB's value {inst.known_optimum}; "
          f"{half} pairs exactly a half-integer apart; reference tour: {source})\n")
    print("| evaluation | pairs unlike double | of them lower | reference tour | highs-bc status | length | bound "
          "| s | nodes | its tour in double |")
    print("|" + "---|" * 10)
    for e in EVALUATIONS:
        D = mats[e]
        diff = D[iu] != double[iu]
        row = [e, str(int(diff.sum())), str(int((D[iu] < double[iu]).sum())), str(length(D, tour))]
        if e in solve_for:
            from solvers.backends.highs_tour import solve_branch_and_cut

            t0 = time.perf_counter()
            res = solve_branch_and_cut(TourProblem(D.astype(float)), time_limit=args.time_limit, seed=0)
            secs = time.perf_counter() - t0
            order = np.asarray(res.solution)
            row += [res.status.name, str(length(D, order)), f"{res.bound:.0f}" if res.bound is not None else "—",
                    f"{secs:.0f}", str(res.metrics.get("nodes", "")), str(length(double, order))]
        else:
            row += ["—"] * 6
        print("| " + " | ".join(row) + " |", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
