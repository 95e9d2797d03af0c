"""The ``navopt`` command line: a thin layer over :func:`solvers.solve` and :func:`solvers.compare`.

``navopt solve FILE.json --method M [--time-limit S] [--plot out.png]``
    solve a model stored as JSON (see :mod:`formulations.app.serialize`) and print the result.
``navopt compare ...``, ``navopt report ...``
    comparisons over suites (see :mod:`formulations.app.compare_cli`).
``navopt demo``
    the main job that ``make demo`` runs.
``navopt methods FILE.json``
    list the methods that apply to a model.
"""

from __future__ import annotations

import argparse
import importlib
import sys

from solvers import Status, solve

from .demo import main as demo_main
from .serialize import load_model


def _cmd_solve(args) -> int:


    model = load_model(args.file)
    res = solve(model, args.method, time_limit=args.time_limit, seed=args.seed)
    print(f"status    {res.status.name}")
    print(f"objective {res.objective}")
    print(f"bound     {res.bound}")
    print(f"gap       {res.gap}")
    print(f"method    {res.method}")
    print("seconds   " + ", ".join(f"{k} {v:.3f}" for k, v in res.timings.items()))
    if res.message:
        print(f"message   {res.message}")
    if res.solution is not None:
        print(f"solution  {res.solution}")
    if res.certificate is not None:
        print(f"certificate {res.certificate}")
    if args.plot and res.solution is not None and hasattr(res.solution, "plot"):
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt

        ax = res.solution.plot()
        ax.figure.savefig(args.plot, dpi=120, bbox_inches="tight")
        plt.close(ax.figure)
        print(f"plot      {args.plot}")
    return 0 if res.status in (Status.OPTIMAL, Status.FEASIBLE, Status.INFEASIBLE) else 1


def _cmd_methods(args) -> int:

    model = load_model(args.file)
    for name, kind in sorted(model.methods().items()):
        print(f"{name:24s} {kind}")
    return 0


def _cmd_demo(args) -> int:

    return demo_main(quick=args.quick)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``navopt``."""
    p = argparse.ArgumentParser(prog="navopt", description="Optimisation models for robot navigation and planning")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve", help="solve a model stored as JSON")
    s.add_argument("file")
    s.add_argument("--method", "-m", required=True)
    s.add_argument("--time-limit", type=float, default=None)
    s.add_argument("--seed", type=int, default=None)
    s.add_argument("--plot", default=None, help="write the solution's plot to this image file")
    s.set_defaults(func=_cmd_solve)
    m = sub.add_parser("methods", help="list the methods that apply to a model stored as JSON")
    m.add_argument("file")
    m.set_defaults(func=_cmd_methods)
    d = sub.add_parser("demo", help="the main job: generate instances, run every method, print the table")
    d.add_argument("--quick", action="store_true", help="smaller instances")
    d.set_defaults(func=_cmd_demo)
    try:
        extra = importlib.import_module("formulations.app.compare_cli")
    except ModuleNotFoundError:
        extra = None
    if extra is not None:
        extra.add_parsers(sub)
    return p


def main(argv=None) -> int:
    """Entry point of the ``navopt`` script."""
    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except (ValueError, TypeError, FileNotFoundError) as exc:
        print(f"navopt: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
