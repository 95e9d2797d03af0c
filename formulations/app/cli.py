"""The ``navopt`` command line: a thin layer over :func:`solvers.solve` and :func:`solvers.compare`.

``navopt solve FILE.json --method M [--time-limit S] [--plot out.png]``
    solve a model stored as JSON (see :mod:`formulations.app.serialize`) and print the result.
``navopt compare ...``, ``navopt report ...``
    comparisons over suites (see :mod:`formulations.app.compare_cli`).
``navopt demo``
    the main job that ``make demo`` runs.
``navopt methods FILE.json [--details]``
    list the methods that apply to a model (with ``--details``: the options each accepts).
``navopt --version``
    the installed version.

Exit codes (``docs/cli.md``): 0 the command ran and the answer verified (for ``solve``: status
``optimal``, ``feasible`` or ``infeasible`` — infeasibility is an answer, with its certificate); 1 the
method came back without an answer (``no_solution``, ``unbounded``, ``error``) or, for ``demo``, some
answer failed verification; 2 a usage error (bad arguments, a missing or malformed file, an unknown
method or option, a corrupt store); 130 interrupted.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sqlite3
import sys
from importlib.metadata import PackageNotFoundError, version

import numpy as np

from solvers import Status, solve

from .demo import main as demo_main
from .serialize import load_model


def navopt_version() -> str:
    """The installed distribution's version (the source tree's when it is not installed)."""
    try:
        return version("navopt")
    except PackageNotFoundError:  # running from a checkout
        return "0.1.0 (not installed)"


def summarise(value, width: int = 100) -> str:
    """A one-line summary of a solution or certificate: its own ``summary()`` when it has one, else its
    type and the sizes of its array fields; never a 74-line array.

    Examples
    --------
    >>> summarise(np.arange(1000.0))
    'ndarray shape (1000,): [  0.   1. ... 998. 999.]'
    >>> summarise([1, 2, 3])
    '[1, 2, 3]'
    """
    if hasattr(value, "summary") and callable(value.summary):
        return str(value.summary())[:width]
    if isinstance(value, np.ndarray):
        with np.printoptions(threshold=6, edgeitems=2, precision=4, linewidth=10**6):
            return f"ndarray shape {value.shape}: {value}"[:width]
    fields = getattr(value, "__dataclass_fields__", None)
    if fields:
        parts = []
        for name in fields:
            v = getattr(value, name, None)
            if isinstance(v, np.ndarray):
                parts.append(f"{name}: array {v.shape}")
            elif isinstance(v, (list, tuple)):
                parts.append(f"{name}: {len(v)} item{'s' if len(v) != 1 else ''}")
            elif v is not None and hasattr(v, "__dataclass_fields__"):
                parts.append(f"{name}: {type(v).__name__}")
            elif isinstance(v, (int, float, str, bool)) or v is None:
                parts.append(f"{name}={v!r}")
        return f"{type(value).__name__}({', '.join(parts)})"[: 3 * width]
    with np.printoptions(threshold=6, edgeitems=2, precision=4):
        text = " ".join(str(value).split())
    return text if len(text) <= width else text[: width - 3] + "..."


def _cmd_solve(args) -> int:
    model = load_model(args.file)
    res = solve(model, args.method, time_limit=args.time_limit, seed=args.seed, verbose=args.verbose)
    print(f"status    {res.status.value}")
    print(f"stopped   {res.termination}")
    print(f"objective {res.objective}")
    print(f"bound     {res.bound}")
    print(f"gap       {res.gap}")
    print(f"method    {res.method}")
    print("seconds   " + ", ".join(f"{k} {v:.3f}" for k, v in res.timings.items()))
    if res.message:
        print(f"message   {res.message}")
    if res.solution is not None:
        print(f"solution  {summarise(res.solution)}")
    if res.certificate is not None:
        print(f"certificate {summarise(res.certificate)}")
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
    if args.details:
        for name, d in sorted(model.methods(details=True).items()):
            print(f"{name:24s} {d['kind']:10s} {', '.join(d['options'])}")
        return 0
    for name, kind in sorted(model.methods().items()):
        print(f"{name:24s} {kind}")
    return 0


def _cmd_demo(args) -> int:
    quick = args.quick or os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")  # as `compare --quick`
    return demo_main(quick=quick, progress=not args.no_progress)


def build_parser() -> argparse.ArgumentParser:
    """The argument parser of ``navopt``."""
    p = argparse.ArgumentParser(prog="navopt", description="Optimisation models for robot navigation and planning",
                                epilog="exit codes: 0 answered (optimal, feasible or infeasible), 1 no answer or a "
                                       "failed verification, 2 usage error; see docs/cli.md")
    p.add_argument("--version", action="version", version=f"navopt {navopt_version()}")
    sub = p.add_subparsers(dest="command", required=True)
    s = sub.add_parser("solve", help="solve a model stored as JSON")
    s.add_argument("file")
    s.add_argument("--method", "-m", required=True)
    s.add_argument("--time-limit", type=float, default=None)
    s.add_argument("--seed", type=int, default=None)
    s.add_argument("--plot", default=None, help="write the solution's plot to this image file")
    s.add_argument("--verbose", "-v", action="store_true", help="show the solver's own log")
    s.set_defaults(func=_cmd_solve)
    m = sub.add_parser("methods", help="list the methods that apply to a model stored as JSON")
    m.add_argument("file")
    m.add_argument("--details", action="store_true", help="the options each method accepts")
    m.set_defaults(func=_cmd_methods)
    d = sub.add_parser("demo", help="the main job: generate instances, run every method, print the table")
    d.add_argument("--quick", action="store_true", help="smaller instances (also when NAVOPT_QUICK=1)")
    d.add_argument("--no-progress", action="store_true", help="no progress bars")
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
    except (ValueError, TypeError, FileNotFoundError, IsADirectoryError, PermissionError) as exc:
        print(f"navopt: error: {exc}", file=sys.stderr)
        return 2
    except sqlite3.DatabaseError as exc:  # a store the store's own checks did not catch
        print(f"navopt: error: the result store is not usable ({exc}); start a new one with --store new.sqlite"
              f" or save its readable rows with navopt compare --repair OLD.sqlite NEW.sqlite", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("navopt: interrupted", file=sys.stderr)
        return 130


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
