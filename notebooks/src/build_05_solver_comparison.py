"""Builds notebooks/05_solver_comparison.ipynb (run from the repository root, then execute it with
``NAVOPT_QUICK=1 python notebooks/src/execute.py notebooks/05_solver_comparison.ipynb``)."""

import nbformat as nbf

cells = []
md = lambda s: cells.append(nbf.v4.new_markdown_cell(s))  # noqa: E731
code = lambda s: cells.append(nbf.v4.new_code_cell(s))  # noqa: E731

md("""# Solver comparison across every model

`solvers.compare` runs every method that applies to every instance, checks every answer with the
model's own `verify()` (a plain form's answer against its constraints), and returns one tidy table.
Each run happens in an isolated worker process with its own time limit; every finished row is
committed to a SQLite store at once, so an interrupted comparison resumes where it stopped.

The suite is built from what exists in the project right now (`formulations.app.suites`): generated
instances of every model family present, seeded random plain forms (MILPs, min-cost flows, tours), and —
where `../shared/instances` is present — TSPLIB and OR-Library instances with their published optima.
Profiles follow Dolan & Moré, *Benchmarking optimization software with performance profiles*,
Math. Programming 91 (2002), §2.""")
code("""import os
import tempfile
import time
import warnings
from pathlib import Path

import matplotlib.pyplot as plt
import pandas as pd

from formulations.app.suites import load_suite, suite_names
from solvers.compare import compare
from solvers.compare.profiles import performance_ratios, plot_gap_bars, plot_performance_profile, plot_profiles_by_family
from solvers.compare.report import summary_table, write_report

QUICK = os.environ.get("NAVOPT_QUICK", "0") not in ("", "0")
TIME_LIMIT = 1.0 if QUICK else 30.0
warnings.simplefilter("ignore", UserWarning)  # a model family mid-change is left out of the suite
pd.set_option("display.width", 160)""")
md("""## The suite

Every model family that exists contributes generated instances; the public sets add instances whose
optimum is published (`known_optimum`), so heuristics are also measured against the literature.""")
code("""forms = load_suite("forms", quick=QUICK)
instances = load_suite("models", quick=QUICK) + ([i for i in forms if i.name.endswith("-0")] if QUICK else forms)
if "tsplib-small" in suite_names():
    tsp = load_suite("tsplib-small", quick=QUICK)
    instances += [i for i in tsp if i.name == "burma14"] if QUICK else tsp[:8]
if "orlib-scp-4" in suite_names():
    instances += load_suite("orlib-scp-4", quick=QUICK)[: 1 if QUICK else 4]
pd.DataFrame([(i.name, type(i.problem).__name__, i.known_optimum, i.source) for i in instances],
             columns=["instance", "type", "known optimum", "source"])""")
md("""## Run every applicable method

`methods="all"` takes, for each instance, every back-end that accepts one of its forms and every
method its model registers. Runs use one thread each and two worker processes.""")
code("""store = Path(tempfile.mkdtemp()) / "comparison.sqlite"
t0 = time.perf_counter()
df = compare(instances, "all", time_limit=TIME_LIMIT, store=store, workers=2, threads=1, progress=False)
print(f"{len(df)} runs in {time.perf_counter() - t0:.1f} s; statuses: {df.status.value_counts().to_dict()}")
df[["instance", "method", "method_kind", "status", "objective", "bound", "gap_to_best", "gap_to_known",
    "seconds"]].head(12)""")
md("""### Per method

Median seconds and gaps to the best *proven* optimum of each instance (an `OPTIMAL` row of any exact
method). A heuristic's gap is never negative: no verified answer beats a proven optimum.""")
code("""summary = summary_table(df)
summary""")
code("""assert (df.gap_to_best.dropna() >= -1e-9).all(), "a verified answer beat a proven optimum"
gaps = df.pivot_table(index="instance", columns="method", values="gap_to_best", aggfunc="median")
(100 * gaps).round(2)""")
md("""## Performance profiles

$\\rho_s(\\tau)$ is the share of instances on which method $s$ is within a factor $\\tau$ of the best
method on that instance — in time (left) and in solution quality $1 + \\text{gap}$ (right). A method
only counts on the instances it applies to and answered; the right end of each curve is the share of
instances it answered at all.""")
code("""fig, axes = plt.subplots(1, 2, figsize=(13, 4.5))
plot_performance_profile(df, "seconds", ax=axes[0])
plot_performance_profile(df, "quality", ax=axes[1])
fig.tight_layout()
plt.show()""")
md("""Profiles over all families mix unlike problems; one family at a time they answer the usual
question "which method should I use for this model?". Time (left) and quality (right) per family:""")
code("""plot_profiles_by_family(df)
plt.show()""")
code("""tours = df[df.problem_type == "TourProblem"]
performance_ratios(tours, "quality").round(3) if len(tours) else "no tour instances\"""")
md("""## Heuristics against the exact optimum

Per instance, each heuristic's gap to the published optimum where there is one, else to the best
proven optimum of the comparison (median over seeds).""")
code("""fig, ax = plt.subplots(figsize=(11, 4))
plot_gap_bars(df, ax=ax)
plt.show()""")
md("""## Resume: nothing lost, nothing repeated

Calling the same comparison again finds every row in the store and runs nothing; after an interruption
(even `kill -9`) it would run only the missing rows. `navopt compare --store FILE` does the same from
the shell, and `navopt report FILE` redraws the HTML report from the store alone.""")
code("""t0 = time.perf_counter()
again = compare(instances, "all", time_limit=TIME_LIMIT, store=store, workers=2, threads=1, progress=False)
print(f"second call: {time.perf_counter() - t0:.2f} s, identical table: {again.equals(df)}")
if not QUICK:  # the HTML report redraws every figure (quick mode: see `navopt report FILE`)
    report = write_report(store, store.with_suffix(".html"))
    print("report:", report, f"({report.stat().st_size // 1024} KiB)")""")
md("""## What failed, and why

A run that errs, hangs past its limit or crashes its worker is a row with status `ERROR` and the reason —
it never stops the sweep and is never counted as solved.""")
code("""errors = df[df.status.isin(["error", "no_solution"])]
errors[["instance", "method", "status", "message"]] if len(errors) else "no failed runs\"""")

nb = nbf.v4.new_notebook()
nb["cells"] = cells
nb["metadata"]["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
nbf.write(nb, "notebooks/05_solver_comparison.ipynb")
print("wrote notebooks/05_solver_comparison.ipynb")
