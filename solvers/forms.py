"""Intermediate forms: the shapes that models compile to and back-ends accept.

Every form is a frozen dataclass of numpy / scipy.sparse data, validated at construction.  A form is
solvable directly (``solve(form, "highs")``); its solution is then the raw one: the ``x`` vector of a
:class:`LinearProgram`, the arc-flow array of a :class:`FlowNetwork`, the node order of a
:class:`TourProblem`.

The one bridge between forms, :func:`flow_to_lp`, lets every flow model be cross-checked on the
LP/MILP back-ends.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Sequence

import numpy as np
import scipy.sparse as sp

__all__ = ["Form", "LinearProgram", "FlowNetwork", "TourProblem", "flow_to_lp", "objective_of"]


def _float_vector(name: str, value: Any, n: int, default: float | None = None) -> np.ndarray:
    if value is None:
        if default is None:
            raise ValueError(f"{name} is required")
        return np.full(n, float(default))
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    if np.isnan(arr).any():
        bad = int(np.flatnonzero(np.isnan(arr))[0])
        raise ValueError(f"{name}[{bad}] is NaN")
    return arr


class Form:
    """Marker base class of the intermediate forms."""

    #: short name used by the registry and in error messages
    form_name = "form"


@dataclass(frozen=True, eq=False)
class LinearProgram(Form):
    r"""A linear or mixed-integer program in HiGHS's own shape.

    .. math::

        \min\; c^\top x + c_0 \quad\text{s.t.}\quad
        \ell_r \le A x \le u_r,\qquad \ell_c \le x \le u_c,\qquad x_j \in \mathbb Z \;(j \in I).

    Parameters
    ----------
    c : array_like, shape (n,)
        Objective coefficients.
    A : scipy.sparse matrix or array_like, shape (m, n)
        Constraint matrix (stored as CSR).
    row_lower, row_upper : array_like, shape (m,)
        Row bounds; use ``-inf`` / ``inf`` for one-sided rows.
    col_lower, col_upper : array_like, shape (n,), optional
        Column bounds; default ``0`` and ``inf``.
    integrality : array_like of bool, shape (n,), optional
        True for integer columns; default all continuous.
    c0 : float
        Constant objective offset.
    col_blocks, row_blocks : dict of str to slice, optional
        Named blocks of the flat column / row index (linopy style), so decoding is slicing.
    col_names, row_names : sequence of str, optional
        Names used by the LP writers; generated from the blocks when absent.

    Examples
    --------
    >>> lp = LinearProgram(c=[1, 1], A=[[1, 2]], row_lower=[2], row_upper=[np.inf])
    >>> lp.num_cols, lp.num_rows, lp.is_mip
    (2, 1, False)
    >>> print(lp.to_lp_text())  # doctest: +NORMALIZE_WHITESPACE
    \ LinearProgram written by navopt
    Minimize
     obj: x0 + x1
    Subject To
     r0: x0 + 2 x1 >= 2
    Bounds
    End
    """

    c: np.ndarray
    A: sp.csr_matrix
    row_lower: np.ndarray
    row_upper: np.ndarray
    col_lower: np.ndarray | None = None
    col_upper: np.ndarray | None = None
    integrality: np.ndarray | None = None
    c0: float = 0.0
    col_blocks: dict[str, slice] = field(default_factory=dict)
    row_blocks: dict[str, slice] = field(default_factory=dict)
    col_names: Sequence[str] | None = None
    row_names: Sequence[str] | None = None

    form_name = "lp"

    def __post_init__(self) -> None:
        c = np.asarray(self.c, dtype=float).ravel()
        if not np.isfinite(c).all():
            bad = int(np.flatnonzero(~np.isfinite(c))[0])
            raise ValueError(f"c[{bad}] = {c[bad]} is not finite")
        n = c.size
        A = sp.csr_matrix(self.A if sp.issparse(self.A) else np.atleast_2d(np.asarray(self.A, dtype=float)))
        if A.shape[0] == 0 and A.shape[1] == 0:
            A = sp.csr_matrix((0, n))
        if A.shape[1] != n:
            raise ValueError(f"A has {A.shape[1]} columns but c has {n} entries")
        if not np.isfinite(A.data).all():
            raise ValueError("A has a non-finite coefficient")
        m = A.shape[0]
        object.__setattr__(self, "c", c)
        object.__setattr__(self, "A", A)
        object.__setattr__(self, "row_lower", _float_vector("row_lower", self.row_lower, m, -np.inf))
        object.__setattr__(self, "row_upper", _float_vector("row_upper", self.row_upper, m, np.inf))
        object.__setattr__(self, "col_lower", _float_vector("col_lower", self.col_lower, n, 0.0))
        object.__setattr__(self, "col_upper", _float_vector("col_upper", self.col_upper, n, np.inf))
        integ = np.zeros(n, dtype=bool) if self.integrality is None else np.asarray(self.integrality, dtype=bool)
        if integ.shape != (n,):
            raise ValueError(f"integrality must have shape ({n},), got {integ.shape}")
        object.__setattr__(self, "integrality", integ)
        object.__setattr__(self, "c0", float(self.c0))
        for name, lo, hi in (("row", self.row_lower, self.row_upper), ("col", self.col_lower, self.col_upper)):
            bad = np.flatnonzero(lo > hi)
            if bad.size:
                i = int(bad[0])
                raise ValueError(f"{name}_lower[{i}] = {lo[i]} exceeds {name}_upper[{i}] = {hi[i]}")

    @property
    def num_cols(self) -> int:
        """Number of variables."""
        return int(self.c.size)

    @property
    def num_rows(self) -> int:
        """Number of constraints."""
        return int(self.A.shape[0])

    @property
    def is_mip(self) -> bool:
        """True when some column is integer."""
        return bool(self.integrality.any())

    def relaxation(self) -> "LinearProgram":
        """The LP relaxation (every column continuous)."""
        return LinearProgram(self.c, self.A, self.row_lower, self.row_upper, self.col_lower, self.col_upper,
                             None, self.c0, dict(self.col_blocks), dict(self.row_blocks), self.col_names,
                             self.row_names)

    def objective(self, x: np.ndarray) -> float:
        """``c @ x + c0``."""
        return float(self.c @ np.asarray(x, dtype=float) + self.c0)

    def residual(self, x: np.ndarray) -> float:
        """Largest violation of any row or column bound at ``x`` (0 when feasible)."""
        x = np.asarray(x, dtype=float)
        ax = self.A @ x
        viol = [0.0]
        if ax.size:
            viol += [float(np.max(self.row_lower - ax, initial=0)), float(np.max(ax - self.row_upper, initial=0))]
        viol += [float(np.max(self.col_lower - x, initial=0)), float(np.max(x - self.col_upper, initial=0))]
        if self.integrality.any():
            xi = x[self.integrality]
            viol.append(float(np.max(np.abs(xi - np.round(xi)), initial=0)))
        return max(viol)

    def names(self) -> tuple[list[str], list[str]]:
        """Column and row names: the given ones, else ``block[i]`` from the blocks, else ``x<j>``/``r<i>``."""

        def make(given, blocks, count, prefix):
            if given is not None:
                return [str(s) for s in given]
            names = [f"{prefix}{i}" for i in range(count)]
            for block, sl in blocks.items():
                for off, i in enumerate(range(*sl.indices(count))):
                    names[i] = f"{block}[{off}]"
            return names

        return (make(self.col_names, self.col_blocks, self.num_cols, "x"),
                make(self.row_names, self.row_blocks, self.num_rows, "r"))

    def to_lp_text(self) -> str:
        """The program in CPLEX LP text format (deterministic, readable; used by golden tests)."""
        cols, rows = self.names()

        def expr(idx, vals):
            out = []
            for j, v in zip(idx, vals):
                if v == 0:
                    continue
                sign = "-" if v < 0 else "+"
                mag = abs(v)
                coef = "" if mag == 1 else f"{mag:.12g} "
                out.append(f"{sign} {coef}{cols[j]}")
            if not out:
                return "0"
            s = " ".join(out)
            return s[2:] if s.startswith("+ ") else "-" + s[1:] if s.startswith("- ") else s

        lines = ["\\ LinearProgram written by navopt", "Minimize"]
        nz = np.flatnonzero(self.c)
        obj = expr(nz, self.c[nz])
        if self.c0:
            obj += f" + {self.c0:.12g}" if self.c0 > 0 else f" - {-self.c0:.12g}"
        lines += [f" obj: {obj}", "Subject To"]
        A = self.A
        for i in range(self.num_rows):
            lo_, hi_ = A.indptr[i], A.indptr[i + 1]
            e = expr(A.indices[lo_:hi_], A.data[lo_:hi_])
            lo, hi = self.row_lower[i], self.row_upper[i]
            if lo == hi:
                lines.append(f" {rows[i]}: {e} = {lo:.12g}")
            else:
                if np.isfinite(lo):
                    lines.append(f" {rows[i]}{'_lo' if np.isfinite(hi) else ''}: {e} >= {lo:.12g}")
                if np.isfinite(hi):
                    lines.append(f" {rows[i]}{'_hi' if np.isfinite(lo) else ''}: {e} <= {hi:.12g}")
        lines.append("Bounds")
        for j in range(self.num_cols):
            lo, hi = self.col_lower[j], self.col_upper[j]
            if lo == 0 and hi == np.inf:
                continue
            los = "-inf" if lo == -np.inf else f"{lo:.12g}"
            his = "+inf" if hi == np.inf else f"{hi:.12g}"
            lines.append(f" {los} <= {cols[j]} <= {his}")
        ints = np.flatnonzero(self.integrality)
        if ints.size:
            lines.append("General")
            lines.append(" " + " ".join(cols[j] for j in ints))
        lines.append("End")
        return "\n".join(lines)

    def write(self, path: str) -> None:
        """Write the program to ``path``; ``.mps`` and ``.lp`` are written by HiGHS (needs highspy)."""
        from .backends.highs import write_model

        write_model(self, str(path))


@dataclass(frozen=True, eq=False)
class FlowNetwork(Form):
    r"""A minimum-cost flow network with arrays of arcs.

    .. math::

        \min \sum_a w_a f_a \quad\text{s.t.}\quad
        \sum_{a \in \delta^+(v)} f_a - \sum_{a \in \delta^-(v)} f_a = b_v,\qquad 0 \le f_a \le u_a .

    Parameters
    ----------
    num_nodes : int
        Nodes are ``0 .. num_nodes-1``.
    tail, head : array_like of int, shape (E,)
        Arc ``a`` goes from ``tail[a]`` to ``head[a]``; parallel arcs are allowed.
    capacity : array_like, shape (E,)
        Upper bounds ``u_a >= 0`` (``inf`` allowed).
    weight : array_like, shape (E,)
        Costs ``w_a`` (finite).
    supply : array_like, shape (num_nodes,)
        ``b_v``: positive at sources, negative at sinks, summing to zero.
        (networkx's ``demand`` is ``-supply``.)
    node_labels : sequence, optional
        A label for each node, for readers and decoding.

    Examples
    --------
    >>> net = FlowNetwork(3, tail=[0, 0, 1], head=[1, 2, 2], capacity=[1, 1, 1], weight=[1, 5, 1],
    ...                   supply=[2, 0, -2])
    >>> net.num_arcs
    3
    >>> lp = flow_to_lp(net)
    >>> lp.num_rows, lp.num_cols
    (3, 3)
    """

    num_nodes: int
    tail: np.ndarray
    head: np.ndarray
    capacity: np.ndarray
    weight: np.ndarray
    supply: np.ndarray
    node_labels: Sequence[Any] | None = None

    form_name = "flow"

    def __post_init__(self) -> None:
        n = int(self.num_nodes)
        if n < 1:
            raise ValueError(f"num_nodes must be positive, got {self.num_nodes}")
        tail = np.asarray(self.tail, dtype=np.int64).ravel()
        head = np.asarray(self.head, dtype=np.int64).ravel()
        if tail.shape != head.shape:
            raise ValueError(f"tail and head differ in length: {tail.size} vs {head.size}")
        for name, arr in (("tail", tail), ("head", head)):
            bad = np.flatnonzero((arr < 0) | (arr >= n))
            if bad.size:
                raise ValueError(f"{name}[{bad[0]}] = {arr[bad[0]]} is not a node in 0..{n - 1}")
        E = tail.size
        cap = _float_vector("capacity", self.capacity, E, np.inf)
        if (cap < 0).any():
            bad = int(np.flatnonzero(cap < 0)[0])
            raise ValueError(f"capacity[{bad}] = {cap[bad]} is negative")
        w = _float_vector("weight", self.weight, E, 0.0)
        if not np.isfinite(w).all():
            bad = int(np.flatnonzero(~np.isfinite(w))[0])
            raise ValueError(f"weight[{bad}] = {w[bad]} is not finite")
        b = _float_vector("supply", self.supply, n, 0.0)
        if not np.isfinite(b).all():
            raise ValueError("supply has a non-finite entry")
        if abs(b.sum()) > 1e-9 * max(1.0, np.abs(b).sum()):
            raise ValueError(f"supply must sum to zero, sums to {b.sum()}")
        if self.node_labels is not None and len(self.node_labels) != n:
            raise ValueError(f"node_labels has {len(self.node_labels)} entries for {n} nodes")
        object.__setattr__(self, "num_nodes", n)
        object.__setattr__(self, "tail", tail)
        object.__setattr__(self, "head", head)
        object.__setattr__(self, "capacity", cap)
        object.__setattr__(self, "weight", w)
        object.__setattr__(self, "supply", b)

    @property
    def num_arcs(self) -> int:
        """Number of arcs."""
        return int(self.tail.size)

    def incidence(self) -> sp.csr_matrix:
        """Node–arc incidence matrix: +1 at the tail, -1 at the head of every arc."""
        E = self.num_arcs
        rows = np.concatenate([self.tail, self.head])
        cols = np.concatenate([np.arange(E), np.arange(E)])
        vals = np.concatenate([np.ones(E), -np.ones(E)])
        return sp.csr_matrix((vals, (rows, cols)), shape=(self.num_nodes, E))

    def objective(self, flow: np.ndarray) -> float:
        """Total cost ``w @ flow``."""
        return float(self.weight @ np.asarray(flow, dtype=float))

    def residual(self, flow: np.ndarray) -> float:
        """Largest violation of conservation or capacity by ``flow``."""
        f = np.asarray(flow, dtype=float)
        cons = self.incidence() @ f - self.supply
        return float(max(np.abs(cons).max(initial=0), np.max(f - self.capacity, initial=0), np.max(-f, initial=0)))

    def is_integral(self) -> bool:
        """True when capacities (finite ones), supplies and weights are all integers."""
        fin = self.capacity[np.isfinite(self.capacity)]
        return bool(np.all(fin == np.round(fin)) and np.all(self.supply == np.round(self.supply))
                    and np.all(self.weight == np.round(self.weight)))

    def to_networkx(self):
        """A ``networkx.MultiDiGraph`` with ``demand``, ``capacity`` and ``weight`` attributes; arc keys
        are the arc indices."""
        import networkx as nx

        g = nx.MultiDiGraph()
        for v in range(self.num_nodes):
            g.add_node(v, demand=-self.supply[v])
        for a in range(self.num_arcs):
            attrs = {"weight": self.weight[a]}
            if np.isfinite(self.capacity[a]):
                attrs["capacity"] = self.capacity[a]
            g.add_edge(int(self.tail[a]), int(self.head[a]), key=a, **attrs)
        return g


def flow_to_lp(net: FlowNetwork, integral: bool = False) -> LinearProgram:
    """The LP of a min-cost flow network: one column per arc, one conservation row per node.

    Parameters
    ----------
    net : FlowNetwork
    integral : bool
        Mark the flows integer (a MILP); not needed for integral data, since the node–arc incidence
        matrix is totally unimodular and LP vertices are integral.

    Returns
    -------
    LinearProgram
        With column block ``"flow"`` and row block ``"conservation"``; its ``x`` is the arc-flow array.
    """
    E = net.num_arcs
    return LinearProgram(
        c=net.weight,
        A=net.incidence(),
        row_lower=net.supply,
        row_upper=net.supply,
        col_lower=np.zeros(E),
        col_upper=net.capacity,
        integrality=np.full(E, bool(integral)),
        col_blocks={"flow": slice(0, E)},
        row_blocks={"conservation": slice(0, net.num_nodes)},
    )


def objective_of(form: Form, solution: Any) -> float:
    """The objective of a raw solution of a form."""
    fn = getattr(form, "solution_objective", None) or getattr(form, "objective", None)
    if fn is None:
        raise TypeError(f"form {type(form).__name__} defines no solution_objective()")
    return fn(solution)


from .tour import TourProblem  # noqa: E402  (defined in its own module, re-exported here)
