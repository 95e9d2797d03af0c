r"""Dolan–Moré performance profiles and gap plots of a comparison table.

For a set of problems :math:`P`, methods :math:`S` and a cost :math:`t_{p,s} > 0` (seconds, or
:math:`1 + \text{gap}` for solution quality; :math:`\infty` when the run failed), the performance
ratio and profile are

.. math::

    r_{p,s} = \frac{t_{p,s}}{\min_{s' \in S} t_{p,s'}}, \qquad
    \rho_s(\tau) = \frac{|\{p \in P : r_{p,s} \le \tau\}|}{|P|},

so :math:`\rho_s(1)` is the share of problems on which method :math:`s` is (one of) the best and
:math:`\rho_s(\tau)` for large :math:`\tau` the share it solves at all.  A problem is an instance;
repeated seeds are summarised by their median cost (a run that failed counts as :math:`\infty`
when most of an instance's runs failed).

References
----------
E. D. Dolan and J. J. Moré, "Benchmarking optimization software with performance profiles",
Mathematical Programming 91 (2002) 201–213, §2 (the definitions above).

Examples
--------
>>> import pandas as pd
>>> df = pd.DataFrame({"instance": ["a", "a", "b", "b"], "method": ["x", "y", "x", "y"],
...                    "status": ["OPTIMAL", "OPTIMAL", "OPTIMAL", "ERROR"],
...                    "seconds": [1.0, 2.0, 3.0, None], "objective": [5.0, 5.0, 7.0, None]})
>>> performance_ratios(df, "seconds").round(2).to_dict()
{'x': {'a': 1.0, 'b': 1.0}, 'y': {'a': 2.0, 'b': inf}}
>>> prof = performance_profile(df, "seconds")
>>> prof.loc[1.0].to_dict(), prof.loc[2.0].to_dict()
({'x': 1.0, 'y': 0.0}, {'x': 1.0, 'y': 0.5})
"""

from __future__ import annotations

import numpy as np

from .core import add_gaps


def _status(df):
    """The status column as :class:`~solvers.Status` values (rows of older stores held the names)."""
    return df.status.astype(str).str.lower()

__all__ = ["performance_costs", "performance_ratios", "performance_profile", "plot_performance_profile",
           "plot_profiles_by_family", "plot_gap_bars", "SOLVED_STATUSES"]

#: statuses that count as "the method answered the problem"
SOLVED_STATUSES = ("optimal", "feasible", "infeasible", "unbounded")

_MEASURES = ("seconds", "quality")


def _reference(df):
    """Per instance: the reference objective for quality (known optimum, else best proven, else best found)."""
    ref = {}
    ok = df[_status(df).isin(["optimal", "feasible"]) & df.objective.notna()]
    for name, g in ok.groupby("instance"):
        maximise = "sense" in g and (g.sense == "max").any()
        known = g.known_optimum.dropna() if "known_optimum" in g else ()
        proven = g[_status(g) == "optimal"].objective
        pool = known if len(known) else proven if len(proven) else g.objective
        ref[name] = float(pool.max() if maximise else pool.min())
    return ref


def performance_costs(df, measure: str = "seconds"):
    """The cost table ``t[p, s]`` (instances × methods) of a comparison table.

    ``measure="seconds"``: the median wall seconds of the answered runs; ``measure="quality"``:
    ``1 + |objective − reference| / max(|reference|, 1e-9)``, where the reference is the instance's
    known optimum, else its best proven optimum, else the best objective any method found.  Runs that
    did not answer cost ``inf``.
    """
    import pandas as pd

    if measure not in _MEASURES:
        raise ValueError(f"measure must be one of {_MEASURES}, got {measure!r}")
    d = df.copy()
    solved = _status(d).isin(SOLVED_STATUSES)
    if measure == "seconds":
        cost = d.seconds.astype(float).clip(lower=1e-6)
    else:
        ref = _reference(d)
        refs = d.instance.map(ref).astype(float)
        obj = d.objective.astype(float)
        cost = 1.0 + (obj - refs).abs() / refs.abs().clip(lower=1e-9)
        solved &= _status(d).isin(["optimal", "feasible"]) & obj.notna() & refs.notna()
    d["_cost"] = np.where(solved, cost, np.inf)
    d["_cost"] = d["_cost"].fillna(np.inf)
    table = d.groupby(["instance", "method"], sort=False)["_cost"].median().unstack("method")
    table = table.reindex(columns=list(dict.fromkeys(d.method)))
    return table.astype(float).fillna(np.inf) if isinstance(table, pd.DataFrame) else table


def performance_ratios(df, measure: str = "seconds"):
    """The ratios ``r[p, s] = t[p, s] / min_s t[p, s]`` (``inf`` where no method answered ``p``)."""
    t = performance_costs(df, measure)
    best = t.min(axis=1)
    with np.errstate(invalid="ignore", divide="ignore"):
        r = t.div(best, axis=0)
    r[~np.isfinite(best.values)] = np.inf
    return r.fillna(np.inf)


def performance_profile(df, measure: str = "seconds", taus=None):
    """``rho[tau, s]``: the share of instances on which method ``s`` is within a factor ``tau`` of the best.

    ``taus`` default: every finite ratio that occurs, and 1.
    """
    import pandas as pd

    r = performance_ratios(df, measure)
    if taus is None:
        vals = r.values[np.isfinite(r.values)]
        taus = np.unique(np.concatenate([[1.0], vals]))
    taus = np.asarray(taus, dtype=float)
    n = max(len(r), 1)
    rho = (r.values[:, :, None] <= taus[None, None, :]).sum(axis=0).T / n  # (tau, method)
    return pd.DataFrame(rho, index=pd.Index(taus, name="tau"), columns=r.columns)


def plot_performance_profile(df, measure: str = "seconds", ax=None, title: str | None = None):
    """Draw the performance profile (step curves on a log₂ τ axis); returns the axes.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"instance": ["a", "a"], "method": ["x", "y"], "status": ["OPTIMAL"] * 2,
    ...                    "seconds": [1.0, 3.0], "objective": [5.0, 5.0]})
    >>> ax = plot_performance_profile(df, "seconds")
    >>> [line.get_label() for line in ax.get_lines()]
    ['x', 'y']

    Curves that coincide are drawn once per method with distinct markers and dashes, and named
    together in the legend (``"a = b"``), so no method hides behind another:

    >>> df2 = df.assign(seconds=[1.0, 1.0])
    >>> [line.get_label() for line in plot_performance_profile(df2, "seconds").get_lines()]
    ['x = y', '_y']
    """
    import matplotlib.pyplot as plt

    if ax is None:
        _, ax = plt.subplots(figsize=(6, 4))
    r = performance_ratios(df, measure)
    finite = r.values[np.isfinite(r.values)]
    worst = float(finite.max()) if finite.size else 1.0
    if measure == "quality" and worst < 1.5:  # gaps of a few percent: a linear axis shows them
        top, log_axis = max(1.01, 1.0 + 1.1 * (worst - 1.0)), False
    else:
        top, log_axis = max(2.0, worst * 1.25), True
    taus = np.unique(np.concatenate([[1.0], finite, [top]]))
    prof = performance_profile(df, measure, taus)
    colours = plt.get_cmap("tab20" if prof.shape[1] > 10 else "tab10").colors
    styles = ("-", "--", ":", "-.")
    markers = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "*")
    twins: dict[str, list[str]] = {}  # first method of each group of coinciding curves -> the group
    for s in prof.columns:
        first = next((f for f in twins if np.allclose(prof[f].values, prof[s].values)), s)
        twins.setdefault(first, []).append(s)
    lead = {s: f for f, group in twins.items() for s in group}
    for i, s in enumerate(prof.columns):
        label = " = ".join(twins[s]) if s in twins else "_" + s  # "_" keeps a twin out of the legend
        ax.step(prof.index, prof[s], where="post", label=label, linewidth=2.4 if lead[s] == s else 1.4,
                color=colours[i % len(colours)], linestyle=styles[i % len(styles)],
                marker=markers[i % len(markers)], markevery=max(1, len(prof) // 8), markersize=5,
                alpha=0.9)
    if log_axis:
        from matplotlib.ticker import FuncFormatter, NullFormatter

        ax.set_xscale("log", base=2)
        ax.xaxis.set_major_formatter(FuncFormatter(lambda v, _: f"{v:g}"))  # plain text: no mathtext cost
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlim(1.0, top)
    ax.set_ylim(-0.02, 1.02)
    ax.set_xlabel("τ (within a factor τ of the best " + ("time)" if measure == "seconds" else "1 + gap)"))
    ax.set_ylabel("share of instances ρ(τ)")
    ax.set_title(title or ("Performance profile: time" if measure == "seconds" else
                           "Performance profile: solution quality"))
    ax.grid(True, alpha=0.3)
    if prof.shape[1] > 5:
        ax.legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    else:
        ax.legend(fontsize=8, loc="lower right")
    return ax


def plot_profiles_by_family(df, by: str = "problem_type"):
    """One row of profiles (time, quality) per problem family with at least two methods; returns the
    figure (None when no family has two methods).

    Profiles over unlike problems mix scales; one family at a time they answer "which method for
    this model?".

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"instance": ["a", "a"], "method": ["x", "y"], "status": ["OPTIMAL"] * 2,
    ...                    "seconds": [1.0, 3.0], "objective": [5.0, 5.0], "problem_type": ["Tour"] * 2})
    >>> [ax.get_title() for ax in plot_profiles_by_family(df).axes]
    ['Tour: time', 'Tour: quality']
    """
    import matplotlib.pyplot as plt

    families = [(k, g) for k, g in df.groupby(by) if g.method.nunique() > 1] if by in df else []
    if not families:
        return None
    fig, axes = plt.subplots(len(families), 2, figsize=(12, 3.4 * len(families)), squeeze=False)
    for (kind, part), row in zip(families, axes):
        plot_performance_profile(part, "seconds", ax=row[0], title=f"{kind}: time")
        plot_performance_profile(part, "quality", ax=row[1], title=f"{kind}: quality")
        row[0].get_legend().remove()  # one legend per family (same methods, same colours)
        row[1].set_ylabel("")
        row[1].legend(fontsize=8, loc="center left", bbox_to_anchor=(1.01, 0.5))
    fig.tight_layout()
    return fig


def plot_gap_bars(df, ax=None, kinds=("heuristic",), title: str | None = None):
    """Per-instance bars of each heuristic's gap (%) to the exact optimum; returns the axes.

    The gap is ``gap_to_known`` where the instance has a published optimum, else ``gap_to_best`` (to
    the best proven optimum of the comparison); the median over seeds is drawn.  Instances without any
    proven optimum are left out.

    Examples
    --------
    >>> import pandas as pd
    >>> df = pd.DataFrame({"instance": ["a", "a"], "method": ["exact", "greedy"], "status": ["OPTIMAL", "FEASIBLE"],
    ...                    "objective": [8.0, 10.0], "method_kind": ["exact", "heuristic"]})
    >>> [round(float(p.get_height()), 1) for p in plot_gap_bars(df).patches]
    [20.0]
    """
    import matplotlib.pyplot as plt


    d = df.copy()
    if "gap_to_best" not in d:
        add_gaps(d)
    if "method_kind" in d and kinds:
        d = d[d.method_kind.isin(kinds)]
    gap = d.gap_to_known.where(d.gap_to_known.notna(), d.gap_to_best)
    d = d.assign(_gap=100.0 * gap).dropna(subset=["_gap"])
    if ax is None:
        _, ax = plt.subplots(figsize=(max(6, 0.5 * d.instance.nunique() + 3), 4))
    if d.empty:
        ax.text(0.5, 0.5, "no heuristic with a proven optimum to compare against", ha="center", va="center",
                transform=ax.transAxes)
        ax.set_axis_off()
        return ax
    table = d.groupby(["instance", "method"], sort=False)._gap.median().unstack("method")
    x = np.arange(len(table))
    width = 0.8 / max(1, table.shape[1])
    for i, m in enumerate(table.columns):
        ax.bar(x + (i - (table.shape[1] - 1) / 2) * width, table[m].values, width, label=m)
    ax.set_xticks(x)
    ax.set_xticklabels(table.index, rotation=45, ha="right", fontsize=8)
    ax.set_ylabel("gap to the optimum (%)")
    ax.set_title(title or "Heuristics against the exact optimum")
    ax.grid(True, axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    return ax
