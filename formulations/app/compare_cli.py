"""The ``navopt compare`` and ``navopt report`` subcommands (a thin layer over :func:`solvers.compare`).

``navopt compare --suite NAME|DIR --methods M [M ...] [--time-limit S] [--repeats R] [--store FILE]
[--executor ADDR] [--report report.html] [--csv FILE] [--parquet FILE] [--quick]``
    run every method on every instance of a suite (see :mod:`formulations.app.suites`); with a store, a
    second call after an interruption runs only what is missing.
``navopt report FILE.sqlite [--out report.html] [--csv FILE] [--parquet FILE]``
    redraw the HTML report (and exports) from a store alone.
``navopt compare --list-suites``
    the suites available here.

Examples
--------
>>> import argparse
>>> p = argparse.ArgumentParser(prog="navopt"); sub = p.add_subparsers(dest="command")
>>> add_parsers(sub)
>>> args = p.parse_args(["compare", "--suite", "forms", "--methods", "highs", "--time-limit", "5"])
>>> args.suite, args.methods, args.time_limit, args.executor
('forms', ['highs'], 5.0, None)
"""

from __future__ import annotations

import sys
from pathlib import Path

from solvers import Status
from solvers.compare import compare
from solvers.compare.report import write_report
from solvers.compare.store import ResultStore, salvage_store

from .suites import load_suite, suite_names

__all__ = ["add_parsers"]

_SHOWN = ["instance", "method", "seed", "status", "objective", "bound", "gap_to_best", "gap_to_known", "seconds"]


def _print_table(df) -> None:
    import pandas as pd

    cols = [c for c in _SHOWN if c in df.columns and not (c == "seed" and df.seed.nunique() <= 1)]
    with pd.option_context("display.max_rows", 500, "display.width", 160):
        print(df[cols].to_string(index=False, float_format=lambda v: f"{v:.6g}", na_rep="-"))
    errors = df[df.status == Status.ERROR]
    for r in errors.itertuples():
        print(f"ERROR {r.instance} {r.method}: {r.message[:200]}", file=sys.stderr)


def _exports(args, store) -> None:
    if getattr(args, "csv", None):
        print(f"csv       {store.to_csv(args.csv)}")
    if getattr(args, "parquet", None):
        try:
            print(f"parquet   {store.to_parquet(args.parquet)}")
        except ImportError as exc:  # an optional engine: a usage error, not a crash
            raise ValueError(str(exc)) from None


def split_methods(values) -> list[str] | str:
    """Method names from ``--methods``: space- or comma-separated, or both (``highs,ssp greedy``).

    Examples
    --------
    >>> split_methods(["highs,ssp", "greedy"]), split_methods(None), split_methods(["all"])
    (['highs', 'ssp', 'greedy'], 'all', 'all')
    """
    if values is None:
        return "all"
    names = [n.strip() for v in values for n in v.split(",") if n.strip()]
    return "all" if names in ([], ["all"]) else list(dict.fromkeys(names))


def _cmd_compare(args) -> int:
    import os

    if args.repair:
        source, target = args.repair
        saved = salvage_store(source, target)
        print(f"repaired  {saved} readable rows of {source} saved in {Path(target).resolve()}")
        return 0
    if args.list_suites:
        for name, desc in suite_names(available_only=False).items():
            mark = "" if name in suite_names() else "  (not available here)"
            print(f"{name:16s} {desc}{mark}")
        return 0
    if not args.suite:
        raise ValueError("--suite is required (a suite name or a folder of model files; see --list-suites)")
    quick = args.quick or os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")
    instances = load_suite(args.suite, quick=quick)
    if not instances:
        raise ValueError(f"suite {args.suite!r} has no instances here")
    methods = split_methods(args.methods)
    store = ResultStore(args.store or ":memory:")
    try:
        df = compare(instances, methods, repeats=args.repeats, time_limit=args.time_limit, store=store,
                     executor=args.executor, workers=args.workers, memory_limit_mb=args.memory_limit,
                     progress=not args.no_progress, **({"verbose": True} if args.verbose else {}))
        _print_table(df)
        notes = df.attrs.get("notes", [])
        for note in notes[:5]:
            print(f"note: {note}", file=sys.stderr)
        if len(notes) > 5:
            print(f"note: ... and {len(notes) - 5} more (method, instance) pairs where the method does not apply",
                  file=sys.stderr)
        if args.store:
            print(f"store     {Path(args.store).resolve()} ({len(store)} rows)")
        if args.report:
            print(f"report    {write_report(df if not args.store else store, args.report).resolve()}")
        _exports(args, store)
    finally:
        store.close()
    return 0


def _cmd_report(args) -> int:
    if not Path(args.store).is_file():
        raise FileNotFoundError(f"no result store at {args.store}")
    with ResultStore(args.store) as store:
        print(f"report    {write_report(store, args.out).resolve()}  ({len(store)} rows)")
        _exports(args, store)
    return 0


def add_parsers(sub) -> None:
    """Add ``compare`` and ``report`` to the ``navopt`` subcommands."""
    c = sub.add_parser("compare", help="run methods over a suite of instances; resumable with --store")
    c.add_argument("--suite", help="a suite name (see --list-suites) or a folder of *.json model files")
    c.add_argument("--methods", "-m", nargs="+", default=None,
                   help="method names, space- or comma-separated (default: every method that applies to each "
                        "instance)")
    c.add_argument("--time-limit", type=float, default=None, help="seconds per run")
    c.add_argument("--repeats", type=int, default=1, help="runs per instance and method, seeds 0..R-1")
    c.add_argument("--store", default=None, help="SQLite file: rows are kept as they finish; rerun to resume")
    c.add_argument("--executor", default=None,
                   help="'local' (default: isolated processes), 'inline', or a Dask scheduler address")
    c.add_argument("--workers", type=int, default=None, help="local worker processes (default: every core)")
    c.add_argument("--memory-limit", type=float, default=None, help="MiB of memory per run")
    c.add_argument("--report", default=None, help="write the HTML report to this file")
    c.add_argument("--csv", default=None, help="export every stored row to this CSV file")
    c.add_argument("--parquet", default=None, help="export every stored row to this Parquet file")
    c.add_argument("--quick", action="store_true", help="the small version of the suite")
    c.add_argument("--no-progress", action="store_true", help="no progress bar")
    c.add_argument("--list-suites", action="store_true", help="list the suites and exit")
    c.add_argument("--verbose", "-v", action="store_true", help="show each solver's own log")
    c.add_argument("--repair", nargs=2, metavar=("DAMAGED", "NEW"), default=None,
                   help="save the readable rows of a damaged store into a new store and exit")
    c.set_defaults(func=_cmd_compare)
    r = sub.add_parser("report", help="redraw the HTML report of a comparison from its store")
    r.add_argument("store", help="the SQLite file written by navopt compare --store")
    r.add_argument("--out", "-o", default="report.html", help="the HTML file to write")
    r.add_argument("--csv", default=None, help="export every stored row to this CSV file")
    r.add_argument("--parquet", default=None, help="export every stored row to this Parquet file")
    r.set_defaults(func=_cmd_report)
