"""The linear / mixed-integer program form (HiGHS's own shape)."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Sequence

import numpy as np
import scipy.sparse as sp

from .base import Form, float_vector

__all__ = ["LinearProgram"]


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
        object.__setattr__(self, "row_lower", float_vector("row_lower", self.row_lower, m, -np.inf))
        object.__setattr__(self, "row_upper", float_vector("row_upper", self.row_upper, m, np.inf))
        object.__setattr__(self, "col_lower", float_vector("col_lower", self.col_lower, n, 0.0))
        object.__setattr__(self, "col_upper", float_vector("col_upper", self.col_upper, n, np.inf))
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
