"""``navopt demo`` — the main job that ``make demo`` runs.

Generates instances here (seeded), runs every installed method of each model on them through
:func:`solvers.compare`, verifies every answer, and prints one table per model family.  Progress is
shown as it runs (a bar per comparison on stderr, a line per section on stdout); the full run stays
within about 1 GB of memory and 90 s on 2 idle cores (every method up to 3000 windows; greedy and
successive shortest paths up to 10⁵ windows).
"""

from __future__ import annotations

import sys
import time

import pandas as pd

from solvers import Status, compare

from ..common.windows import random_windows
from ..disjoint_paths import KDisjointPaths
from .suites import load_suite

COLUMNS = ["instance", "method", "status", "objective", "bound", "gap_to_best", "seconds"]


def _print_table(title: str, df: pd.DataFrame) -> None:
    cols = [c for c in COLUMNS if c in df.columns]
    with pd.option_context("display.max_rows", 200, "display.width", 160, "display.float_format", "{:.7g}".format):
        print(f"\n=== {title} ===")
        print(df[cols].to_string(index=False))


def section_disjoint_paths(quick: bool, progress: bool = True) -> pd.DataFrame:
    """Uniform landmark selection (Deng et al. §3): window instances and a grid graph."""
    import networkx as nx
    import numpy as np


    sizes = [300, 3000] if quick else [1000, 3000]  # every method (the MILP back-ends take ~15 s at m = 10⁴)
    problems = {}
    for m in sizes:
        w = random_windows(m, seed=m)
        for k in (1, 2, 3):
            problems[f"windows m={m} k={k}"] = KDisjointPaths.from_windows(w, k)
    large = {}
    for m in ([30000] if quick else [10000, 100000]):  # the flow methods only
        w = random_windows(m, seed=m)
        for k in (1, 2, 3):
            large[f"windows m={m} k={k}"] = KDisjointPaths.from_windows(w, k)
    g = nx.grid_2d_graph(8, 12)
    rng = np.random.default_rng(0)
    nx.set_node_attributes(g, {v: float(rng.integers(1, 10)) for v in g}, "weight")
    problems["grid 8x12 k=2"] = KDisjointPaths(g, (0, 0), (7, 11), 2)
    problems["grid 8x12 k=3 (corner has 2 neighbours: infeasible)"] = KDisjointPaths(g, (0, 0), (7, 11), 3)
    fast = ["greedy", "ssp", "highs", "ortools", "scipy"]
    small = compare(problems, fast, time_limit=60, progress=progress)
    big = compare(large, ["greedy", "ssp"], time_limit=60, progress=progress)
    return pd.concat([small, big], ignore_index=True)


def section_all_families(quick: bool, progress: bool = True) -> pd.DataFrame:
    """Every model family on the small instances of the ``models`` suite, every method that applies."""
    return compare(load_suite("models", quick=True), "all", time_limit=20, progress=progress)


SECTIONS = [
    ("k vertex-disjoint paths / uniform landmark selection (paper 000 §3)", section_disjoint_paths),
    ("every model family, every method that applies (the 'models' suite)", section_all_families),
]


def main(quick: bool = False, progress: bool = True) -> int:
    """Run every section and print its table; returns 0 when every answer verified.

    ``progress``: a progress bar per comparison (on stderr) beside the section lines (stdout)."""
    t0 = time.perf_counter()
    bad = 0
    print(f"navopt demo ({'quick' if quick else 'full'}): {len(SECTIONS)} sections", flush=True)
    for i, (title, fn) in enumerate(SECTIONS, 1):
        print(f"[{i}/{len(SECTIONS)}] {title} ... ({time.perf_counter() - t0:.0f} s)", flush=True)
        df = fn(quick, progress)
        _print_table(title, df)
        sys.stdout.flush()
        bad += int((df["status"] == Status.ERROR).sum())
    print(f"\nall answers verified by each model's verify(); {bad} errors; {time.perf_counter() - t0:.1f} s")
    return 1 if bad else 0
