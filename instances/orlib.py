"""Readers for the OR-Library set-cover files (Beasley) and the Steiner triple covering files.

OR-Library SCP format (``scp41.txt`` ... ``scpe5.txt``)::

    m n
    c_1 c_2 ... c_n                      (costs, wrapped over several lines)
    for each row i = 1..m:  k_i  j_1 ... j_{k_i}   (1-based columns covering row i, wrapped)

Steiner triple covering format (``steiner/data.9`` ...)::

    n m
    then m lines of three 1-based column indices (unit costs)

Both are read into a :class:`SetCoverData` (costs and a CSR row → column incidence).  The
model that solves them is :class:`formulations.SetCoverPlacement` (``from_orlib``).

References
----------
J. E. Beasley, "An algorithm for set covering problems", EJOR 31 (1987) 85-93; OR-Library
``scpinfo.html``.  D. R. Fulkerson et al., "Two computationally difficult set covering problems that
arise in computing the 1-width of incidence matrices of Steiner triple systems", Math. Prog. Study 2
(1974).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np
import scipy.sparse as sp

from . import ParseError, read_text

__all__ = ["SetCoverData", "read_orlib_scp", "read_steiner_triple", "orlib_scp_name"]


@dataclass(frozen=True, eq=False)
class SetCoverData:
    """A set-cover instance as read from a file.

    Attributes
    ----------
    name : str
        Instance name (``"scp41"``, ``"stn27"``).
    costs : numpy.ndarray, shape (n,)
        Column costs.
    incidence : scipy.sparse.csr_matrix, shape (m, n)
        ``incidence[i, j] = 1`` when column ``j`` covers row ``i``.
    """
    name: str
    costs: np.ndarray
    incidence: sp.csr_matrix

    @property
    def num_rows(self) -> int:
        """Number of rows (elements to cover)."""
        return int(self.incidence.shape[0])

    @property
    def num_cols(self) -> int:
        """Number of columns (sets)."""
        return int(self.incidence.shape[1])


def _tokens(path: Path) -> list[tuple[int, str]]:
    out = []
    for lineno, line in enumerate(read_text(path).splitlines(), start=1):
        out.extend((lineno, tok) for tok in line.split())
    return out


def _int(tok: tuple[int, str], path: Path, what: str) -> int:
    lineno, s = tok
    try:
        return int(s)
    except ValueError:
        raise ParseError(path, lineno, f"{what}: expected an integer, got {s!r}") from None


def read_orlib_scp(path: str | Path) -> SetCoverData:
    """Read an OR-Library set-cover file (``scpXX.txt``).

    Parameters
    ----------
    path : str or Path

    Returns
    -------
    SetCoverData

    Raises
    ------
    instances.ParseError
        Truncated file, a non-integer token, a column index outside ``1..n``, or an empty row.

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "tiny.txt")
    ...     _ = open(p, "w").write("2 3\\n 1 2 3\\n 2 1 2\\n 1 3\\n")
    ...     data = read_orlib_scp(p)
    >>> data.num_rows, data.num_cols, data.costs.tolist()
    (2, 3, [1.0, 2.0, 3.0])
    >>> data.incidence.toarray().astype(int).tolist()
    [[1, 1, 0], [0, 0, 1]]
    """
    path = Path(path)
    toks = _tokens(path)
    if len(toks) < 2:
        raise ParseError(path, 1, "expected 'm n' on the first line")
    m, n = _int(toks[0], path, "number of rows"), _int(toks[1], path, "number of columns")
    if m < 1 or n < 1:
        raise ParseError(path, toks[0][0], f"m = {m} and n = {n} must be positive")
    pos = 2
    if len(toks) < pos + n:
        raise ParseError(path, toks[-1][0], f"file ends inside the {n} column costs")
    costs = np.empty(n)
    for j, (lineno, t) in enumerate(toks[pos:pos + n]):
        try:
            costs[j] = float(t)
        except ValueError:
            raise ParseError(path, lineno, f"column cost {j + 1}: expected a number, got {t!r}") from None
        if not (np.isfinite(costs[j]) and costs[j] >= 0):
            raise ParseError(path, lineno, f"column cost {j + 1} = {t!r} must be finite and non-negative")
    pos += n
    indptr = [0]
    indices: list[int] = []
    for i in range(m):
        if pos >= len(toks):
            raise ParseError(path, toks[-1][0], f"file ends before row {i + 1} of {m}")
        k = _int(toks[pos], path, f"row {i + 1} size")
        line = toks[pos][0]
        pos += 1
        if k < 1:
            raise ParseError(path, line, f"row {i + 1} is covered by no column (size {k})")
        if pos + k > len(toks):
            raise ParseError(path, toks[-1][0], f"file ends inside row {i + 1}")
        cols = [_int(t, path, f"row {i + 1} column") for t in toks[pos:pos + k]]
        pos += k
        bad = [c for c in cols if not 1 <= c <= n]
        if bad:
            raise ParseError(path, line, f"row {i + 1} names column {bad[0]} outside 1..{n}")
        indices.extend(c - 1 for c in cols)
        indptr.append(len(indices))
    if pos != len(toks):
        raise ParseError(path, toks[pos][0], f"unexpected data after the {m} rows")
    inc = sp.csr_matrix((np.ones(len(indices)), np.array(indices, dtype=np.int64), np.array(indptr)),
                        shape=(m, n))
    inc.sum_duplicates()
    inc.data[:] = 1.0
    return SetCoverData(path.stem, costs, inc)


def read_steiner_triple(path: str | Path) -> SetCoverData:
    """Read a Steiner triple covering file (``data.9`` ... ``data.243``; unit costs).

    Examples
    --------
    >>> import tempfile, os
    >>> with tempfile.TemporaryDirectory() as d:
    ...     p = os.path.join(d, "data.3")
    ...     _ = open(p, "w").write("3 1\\n1 2 3\\n")
    ...     read_steiner_triple(p).incidence.toarray().tolist()
    [[1.0, 1.0, 1.0]]
    """
    path = Path(path)
    lines = [ln for ln in read_text(path).splitlines() if ln.strip()]
    if not lines:
        raise ParseError(path, 1, "empty file")
    head = lines[0].split()
    if len(head) != 2:
        raise ParseError(path, 1, "expected 'n m' on the first line")
    n, m = int(head[0]), int(head[1])
    if len(lines) - 1 < m:
        raise ParseError(path, len(lines), f"expected {m} triples, found {len(lines) - 1}")
    try:
        tri = np.array([[int(v) for v in ln.split()] for ln in lines[1:m + 1]], dtype=np.int64)
    except ValueError as exc:
        raise ParseError(path, None, f"bad triple: {exc}") from None
    if tri.shape != (m, 3) or tri.min() < 1 or tri.max() > n:
        raise ParseError(path, None, f"triples must be 3 column indices in 1..{n}")
    rows = np.repeat(np.arange(m), 3)
    inc = sp.csr_matrix((np.ones(3 * m), (rows, tri.ravel() - 1)), shape=(m, n))
    inc.data[:] = 1.0
    return SetCoverData(f"stn{n}", np.ones(n), inc)


def orlib_scp_name(label: str) -> str:
    """File stem of a Beasley instance label: ``"4.1"`` → ``"scp41"``, ``"A.3"`` → ``"scpa3"``.

    Examples
    --------
    >>> orlib_scp_name("4.10"), orlib_scp_name("E.1")
    ('scp410', 'scpe1')
    """
    cls, _, num = label.partition(".")
    if not num:
        raise ValueError(f"label must look like '4.1' or 'A.2', got {label!r}")
    return f"scp{cls.lower()}{num}"
