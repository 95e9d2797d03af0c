"""An HTML report of a comparison, drawn from its table or from its store alone.

The report is one self-contained HTML file (images embedded as PNG data, no script): a summary per
method (runs, statuses, median seconds and gaps), Dolan–Moré performance profiles of time and of
solution quality, per-instance gap bars of the heuristics against the exact optimum, the full table,
and the machine and package versions the sweep ran on.

Examples
--------
>>> import tempfile, os
>>> from solvers import LinearProgram
>>> from solvers.compare import compare
>>> lp = LinearProgram(c=[1.0], A=[[1.0]], row_lower=[2.0], row_upper=[3.0])
>>> df = compare({"tiny": lp}, ["highs"], executor="inline", progress=False)
>>> path = write_report(df, os.path.join(tempfile.mkdtemp(), "report.html"))
>>> "Performance profile" in path.read_text()
True
"""

from __future__ import annotations

import base64
import html
import io
from pathlib import Path
from typing import Any

from .core import tidy
from .profiles import plot_gap_bars, plot_performance_profile, plot_profiles_by_family
from .store import ResultStore
from .tasks import machine_info
from ..result import Status

__all__ = ["write_report", "summary_table", "report_html"]

_TABLE_COLUMNS = ["instance", "method", "seed", "status", "objective", "bound", "gap", "gap_to_best",
                  "gap_to_known", "known_optimum", "seconds", "peak_memory_mb", "message"]

_CSS = """
body{font-family:system-ui,-apple-system,Segoe UI,Helvetica,Arial,sans-serif;margin:2em;color:#222;max-width:1200px}
h1{font-size:1.6em} h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;font-size:.85em;margin:.5em 0}
th,td{border:1px solid #ccc;padding:.25em .5em;text-align:right} th{background:#f3f3f3}
td:first-child,td:nth-child(2){text-align:left}
td.message,th.message{text-align:left;white-space:normal;overflow-wrap:anywhere;min-width:18em;max-width:36em}
.figs{display:flex;flex-wrap:wrap;gap:1em} .figs figure{margin:0} .figs img{max-width:100%;border:1px solid #eee}
.ERROR{color:#b00020} .note{color:#555;font-size:.9em}
"""


def _load(source: Any):
    """(table, meta) from a DataFrame, a ResultStore or a store path."""
    import pandas as pd


    if isinstance(source, pd.DataFrame):
        return tidy(source.copy()), {"machine": machine_info()}
    if isinstance(source, (str, Path)):
        if not Path(source).is_file():
            raise FileNotFoundError(f"no result store at {source}")
        with ResultStore(source) as st:
            return tidy(st.rows()), st.meta()
    if isinstance(source, ResultStore):
        return tidy(source.rows()), source.meta()
    raise TypeError(f"source must be a DataFrame, a ResultStore or a path, got {type(source).__name__}")


def summary_table(df):
    """Per method: runs, status counts, median seconds, median and worst gap to the best proven optimum.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"instance": ["a", "a"], "method": ["x", "y"], "status": ["OPTIMAL", "FEASIBLE"],
    ...                    "seconds": [1.0, 0.5], "objective": [5.0, 6.0], "gap_to_best": [0.0, 1 / 6]})
    >>> row = summary_table(df).loc["y"]
    >>> int(row.runs), int(row.feasible), float(row["median seconds"])
    (1, 1, 0.5)
    """
    import pandas as pd

    df = df.assign(status=df.status.astype(str).str.lower())  # rows of older stores held the names
    g = df.groupby("method", sort=True)
    out = pd.DataFrame({"runs": g.size()})
    counts = df.pivot_table(index="method", columns="status", values="instance", aggfunc="count", fill_value=0)
    for s in Status:
        if s in (Status.OPTIMAL, Status.FEASIBLE, Status.INFEASIBLE, Status.NO_SOLUTION, Status.ERROR) \
                or s.value in counts:
            out[s.value] = counts[s.value].reindex(out.index).fillna(0).astype(int) if s.value in counts else 0
    out["median seconds"] = g.seconds.median()
    out["median gap to best"] = g.gap_to_best.median()
    out["worst gap to best"] = g.gap_to_best.max()
    return out


def _png(fig) -> str:
    import matplotlib.pyplot as plt

    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=100, bbox_inches="tight")
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _figures(df) -> list[tuple[str, str, str]]:
    import matplotlib

    matplotlib.use("Agg", force=False)
    import matplotlib.pyplot as plt


    figs = []
    for measure, fid in (("seconds", "profile-time"), ("quality", "profile-quality")):
        fig, ax = plt.subplots(figsize=(10.5, 5))
        plot_performance_profile(df, measure, ax=ax)
        figs.append((fid, ax.get_title(), _png(fig)))
    fig, ax = plt.subplots(figsize=(max(10.5, 0.45 * df.instance.nunique() + 3), 5))
    plot_gap_bars(df, ax=ax)
    figs.append(("gap-bars", "Heuristics against the exact optimum", _png(fig)))
    if "problem_type" in df and df.problem_type.nunique() > 1:  # one family at a time: which method for it?
        fig = plot_profiles_by_family(df)
        if fig is not None:
            figs.append(("profiles-by-family", "Performance profiles per problem family", _png(fig)))
    return figs


def report_html(df, meta: dict | None = None, title: str = "navopt solver comparison") -> str:
    """The HTML text of the report of table ``df`` (``meta``: the store's machine and call records)."""
    import pandas as pd


    df = tidy(df.copy())
    meta = meta or {}
    esc = html.escape
    parts = [f"<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'><title>{esc(title)}</title>",
             "<link rel='icon' href='data:,'>", f"<style>{_CSS}</style></head><body>", f"<h1>{esc(title)}</h1>"]
    n_inst, n_meth = df.instance.nunique(), df.method.nunique()
    parts.append(f"<p>{len(df)} runs: {n_inst} instances × {n_meth} methods"
                 + (f" × {df.seed.nunique()} seeds" if "seed" in df and df.seed.nunique() > 1 else "")
                 + ". Every answer was checked by the model's own <code>verify()</code>; an answer that"
                 " failed it is an ERROR row.</p>")
    parts.append("<h2>Summary per method</h2>")
    summary = summary_table(df)  # the methods as a column: one header row, not a second one for the index
    parts.append(summary.rename_axis(None).reset_index(names="method").to_html(
        index=False, float_format=lambda v: f"{v:.4g}", na_rep="–", border=0))
    parts.append("<h2>Performance profiles and gaps</h2><div class='figs'>")
    for fid, caption, data in _figures(df):
        parts.append(f"<figure><img id='{fid}' alt='{esc(caption)}' src='data:image/png;base64,{data}'>"
                     f"<figcaption>{esc(caption)}</figcaption></figure>")
    parts.append("</div><p class='note'>Profiles after Dolan &amp; Moré (2002): ρ(τ) is the share of instances on"
                 " which a method is within a factor τ of the best; a failed run never counts. Quality is"
                 " 1 + gap to the known optimum, else to the best proven optimum, else to the best objective"
                 " found. Curves that coincide are named together in the legend (\"a = b\") and drawn with"
                 " distinct markers and dashes.</p>")
    parts.append("<h2>All runs</h2><p class='note'>Sorted by instance, then method.</p>")
    cols = [c for c in _TABLE_COLUMNS if c in df.columns]
    table = df[cols].sort_values([c for c in ("instance", "method", "seed") if c in cols], kind="stable")
    text = table.to_html(index=False, float_format=lambda v: f"{v:.6g}", na_rep="–", border=0, escape=True)
    if "message" in cols:  # the last column: left-aligned and wrapping (see _CSS)
        text = text.replace("<th>message</th>", "<th class='message'>message</th>")
        text = "</tr>".join(_mark_last_cell(chunk) for chunk in text.split("</tr>"))
    parts.append(text)
    parts.append("<h2>Machine and versions</h2>")
    machine = dict(meta.get("machine") or {})
    if machine:
        parts.append(pd.DataFrame({"value": machine}).to_html(border=0))
    call = meta.get("call")
    if call:
        parts.append("<p class='note'>Last call: " + esc(", ".join(f"{k} = {v}" for k, v in call.items()))
                     + "</p>")
    parts.append("</body></html>")
    return "\n".join(parts)


def _mark_last_cell(row_html: str) -> str:
    """Give the last ``<td>`` of one table row the class ``message``."""
    at = row_html.rfind("<td>")
    return row_html if at < 0 else row_html[:at] + "<td class='message'>" + row_html[at + 4:]


def write_report(source: Any, path: str | Path = "report.html", title: str = "navopt solver comparison") -> Path:
    """Write the HTML report of a comparison table, a :class:`~solvers.compare.store.ResultStore` or a store file.

    Parameters
    ----------
    source : pandas.DataFrame, ResultStore, str or Path
        The table returned by :func:`solvers.compare`, or the store it wrote (the report is then
        redrawn from the store alone, with the machine record of the sweep).
    path : str or Path
        The HTML file to write.
    title : str
        Heading of the report.

    Returns
    -------
    Path
        The file written.
    """
    df, meta = _load(source)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(report_html(df, meta, title), encoding="utf-8")
    return path
