"""Reader of generalised-TSP instances: GTSPLIB files and the GLNS "N: / M:" matrix format.

GTSPLIB (Fischetti, Salazar & Toth; files as distributed with GLNS.jl) extends TSPLIB95 with a
``GTSP_SETS`` keyword and a ``GTSP_SET_SECTION`` whose records are ``set-id node node ... -1``.
Distances follow TSPLIB95: ``EUC_2D`` is the Euclidean distance rounded to the nearest integer
(``int(d + 0.5)``), ``CEIL_2D`` rounds up, ``EXPLICIT`` matrices are given in full or as triangles.

The small GLNS matrix format is ``N: <nodes>``, ``M: <sets>``, one line per set (``set-id
members...``), then the ``N x N`` matrix.

Examples
--------
>>> text = '''NAME : toy
... TYPE : GTSP
... DIMENSION : 4
... GTSP_SETS : 2
... EDGE_WEIGHT_TYPE : EUC_2D
... NODE_COORD_SECTION
... 1 0 0
... 2 3 4
... 3 6 0
... 4 0 9
... GTSP_SET_SECTION
... 1 1 2 -1
... 2 3 4 -1
... EOF'''
>>> inst = parse_gtsplib(text)
>>> inst.name, inst.n, len(inst.clusters), float(inst.distances[0, 1])
('toy', 4, 2, 5.0)
>>> [c.tolist() for c in inst.clusters]
[[0, 1], [2, 3]]

References
----------
M. Fischetti, J. J. Salazar González, P. Toth, "A branch-and-cut algorithm for the symmetric
generalized traveling salesman problem", Operations Research 45(3), 1997 (the GTSPLIB instances).
S. L. Smith, F. Imeson, "GLNS: An effective large neighborhood search heuristic for the
generalized traveling salesman problem", Computers & Operations Research 87, 2017.
"""

from __future__ import annotations

import csv
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from solvers.forms import TourProblem

from . import ParseError, read_text, shared_instances_dir

__all__ = ["GTSPInstance", "read_gtsplib", "parse_gtsplib", "gtsplib_best_known", "gtsplib_dir"]


@dataclass(frozen=True, eq=False)
class GTSPInstance:
    """A generalised TSP instance: a distance matrix and a partition of its nodes into clusters.

    Attributes
    ----------
    name : str
    distances : numpy.ndarray, shape (n, n)
        Integer-valued for GTSPLIB files (TSPLIB rounding); the diagonal is 0.
    clusters : tuple of numpy.ndarray
        0-based node indices of every cluster, in file order.
    coordinates : numpy.ndarray or None, shape (n, 2)
        Node coordinates when the file gives them.
    """
    name: str
    distances: np.ndarray
    clusters: tuple
    coordinates: np.ndarray | None = None

    @property
    def n(self) -> int:
        """Number of nodes."""
        return int(self.distances.shape[0])

    def tour_problem(self):
        """The :class:`solvers.TourProblem` (closed tour, exactly one node per cluster)."""
        return TourProblem(self.distances, clusters=self.clusters)


def gtsplib_dir() -> Path | None:
    """``../shared/instances/gtsp/glns_examples`` or None where absent."""
    d = shared_instances_dir()
    if d is None or not (d / "gtsp" / "glns_examples").is_dir():
        return None
    return d / "gtsp" / "glns_examples"


def gtsplib_best_known(path: str | Path | None = None) -> dict[str, float]:
    """``{instance name: best-known value}`` from ``glns_reference_bks.csv`` (columns Name, BestKnown).

    Returns an empty dict when the file is absent.
    """
    if path is None:
        d = shared_instances_dir()
        if d is None:
            return {}
        path = d / "gtsp" / "glns_reference_bks.csv"
    path = Path(path)
    if not path.is_file():
        return {}
    with path.open() as fh:
        return {row["Name"].strip(): float(row["BestKnown"]) for row in csv.DictReader(fh)}


def read_gtsplib(path: str | Path) -> GTSPInstance:
    """Read a GTSPLIB (or GLNS matrix-format) file.

    Raises
    ------
    ParseError
        Malformed file; the message names the file and line.
    """
    path = Path(path)
    return parse_gtsplib(read_text(path), source=path)


def _nint(x: np.ndarray) -> np.ndarray:
    return np.floor(x + 0.5)


def _explicit(values: list[float], n: int, fmt: str, source) -> np.ndarray:
    v = np.asarray(values, dtype=float)
    if not np.isfinite(v).all():
        raise ParseError(source, None, f"EDGE_WEIGHT_SECTION holds a non-finite value {v[~np.isfinite(v)][0]}")
    if fmt == "FULL_MATRIX":
        need = n * n
        if v.size < need:
            raise ParseError(source, None, f"EDGE_WEIGHT_SECTION has {v.size} values, FULL_MATRIX needs {need}")
        return v[:need].reshape(n, n).copy()
    if fmt not in ("UPPER_ROW", "LOWER_ROW", "UPPER_DIAG_ROW", "LOWER_DIAG_ROW"):
        raise ParseError(source, None, f"EDGE_WEIGHT_FORMAT = {fmt!r} is not supported")
    need = n * (n - 1) // 2 + (n if "DIAG" in fmt else 0)
    if v.size < need:
        raise ParseError(source, None, f"EDGE_WEIGHT_SECTION has {v.size} values, {fmt} needs {need}")
    i, j = {"UPPER_ROW": np.triu_indices(n, 1), "LOWER_ROW": np.tril_indices(n, -1),
            "UPPER_DIAG_ROW": np.triu_indices(n), "LOWER_DIAG_ROW": np.tril_indices(n)}[fmt]
    d = np.zeros((n, n))
    d[i, j] = v[: i.size]
    d[j, i] = v[: i.size]
    return d


def _parse_glns_matrix(lines: list[str], source) -> GTSPInstance:
    header = {}
    k = 0
    while k < len(lines) and ":" in lines[k]:
        key, _, val = lines[k].partition(":")
        header[key.strip().upper()] = val.strip()
        k += 1
    try:
        n, m = int(header["N"]), int(header["M"])
    except (KeyError, ValueError):
        raise ParseError(source, 1, "GLNS matrix format needs 'N: <nodes>' and 'M: <sets>'") from None
    if not (1 <= n <= len(lines) * 1000 and 1 <= m <= n):
        raise ParseError(source, 1, f"N = {n}, M = {m}: need 1 <= M <= N and N no larger than the file")
    clusters = []
    for s in range(m):
        if k >= len(lines):
            raise ParseError(source, None, f"file ends before set {s + 1} of {m}")
        nums = lines[k].split()
        try:
            clusters.append(np.asarray([int(t) - 1 for t in nums[1:]], dtype=np.int64))
        except ValueError:
            raise ParseError(source, None, f"set {s + 1}: expected integers, got {lines[k]!r}") from None
        k += 1
    values = " ".join(lines[k:]).split()
    if len(values) < n * n:
        raise ParseError(source, None, f"the matrix has {len(values)} values, N = {n} needs {n * n}")
    try:
        vals = [float(t) for t in values]
    except ValueError as exc:
        raise ParseError(source, None, f"matrix: {exc}") from None
    d = _explicit(vals, n, "FULL_MATRIX", source)
    return _finish("glns", d, clusters, None, source)


def _finish(name, d, clusters, coords, source) -> GTSPInstance:
    n = d.shape[0]
    np.fill_diagonal(d, 0.0)
    members = np.concatenate(clusters) if clusters else np.zeros(0, dtype=np.int64)
    if members.size and (members.min() < 0 or members.max() >= n):
        raise ParseError(source, None, f"a set names a node outside 1..{n}")
    if np.unique(members).size != n or members.size != n:
        raise ParseError(source, None, "the sets do not partition the nodes (each node in exactly one set)")
    d.setflags(write=False)
    return GTSPInstance(name, d, tuple(clusters), coords)


def parse_gtsplib(text: str, source: str | Path = "<string>") -> GTSPInstance:
    """Parse the text of a GTSPLIB file (see :func:`read_gtsplib`)."""
    lines = [ln.strip() for ln in text.splitlines()]
    lines = [ln for ln in lines if ln]
    if lines and lines[0].upper().startswith("N:"):
        return _parse_glns_matrix(lines, source)
    spec: dict[str, str] = {}
    coords_rows: list[list[float]] = []
    weights: list[float] = []
    sets_tokens: list[int] = []
    section = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line:
            continue
        upper = line.upper()
        if upper == "EOF":
            break
        head = upper.split()[0].rstrip(":")
        if head.endswith("_SECTION"):
            section = head
            continue
        if ":" in line and line[0].isalpha():
            key, _, val = line.partition(":")
            spec[key.strip().upper()] = val.strip()
            section = None
            continue
        try:
            nums = [float(t) for t in line.split()]
        except ValueError:
            raise ParseError(source, lineno, f"expected numbers in {section}, got {line!r}") from None
        if section == "NODE_COORD_SECTION":
            if len(nums) < 3:
                raise ParseError(source, lineno, f"a node needs 'index x y', got {line!r}")
            coords_rows.append(nums[:3])
        elif section == "EDGE_WEIGHT_SECTION":
            weights.extend(nums)
        elif section == "GTSP_SET_SECTION":
            if any(x != int(x) for x in nums if np.isfinite(x)) or not np.isfinite(nums).all():
                raise ParseError(source, lineno, f"GTSP_SET_SECTION: expected integers, got {line!r}")
            sets_tokens.extend(int(x) for x in nums)
        elif section == "DISPLAY_DATA_SECTION":
            pass
        else:
            raise ParseError(source, lineno, f"data outside a known section: {line!r}")
    try:
        n = int(spec["DIMENSION"])
    except (KeyError, ValueError):
        raise ParseError(source, None, "DIMENSION is missing or not an integer") from None
    tokens = len(text.split())
    if not 1 <= n <= tokens:
        raise ParseError(source, None, f"DIMENSION = {n} must be in 1..{tokens} (the numbers in the file)")
    wtype = spec.get("EDGE_WEIGHT_TYPE", "").upper()
    coords = None
    if wtype in ("EUC_2D", "CEIL_2D"):
        if len(coords_rows) != n:
            raise ParseError(source, None, f"NODE_COORD_SECTION has {len(coords_rows)} nodes, DIMENSION = {n}")
        arr = np.asarray(coords_rows)
        bad = ~np.isfinite(arr) | (np.abs(np.nan_to_num(arr)) > 1e15)
        if bad.any():
            raise ParseError(source, None, f"NODE_COORD_SECTION: node {arr[np.flatnonzero(bad.any(1))[0], 0]} has a "
                                           "non-finite or huge coordinate (|x| > 1e15)")
        if not np.array_equal(np.sort(arr[:, 0]), np.arange(1, n + 1)):
            raise ParseError(source, None, f"NODE_COORD_SECTION: node ids must be the integers 1..{n} once each")
        order = np.argsort(arr[:, 0], kind="stable")
        coords = arr[order, 1:3]
        diff = coords[:, None, :] - coords[None, :, :]
        raw = np.sqrt((diff ** 2).sum(-1))
        d = _nint(raw) if wtype == "EUC_2D" else np.ceil(raw - 1e-9)
    elif wtype == "EXPLICIT":
        d = _explicit(weights, n, spec.get("EDGE_WEIGHT_FORMAT", "FULL_MATRIX").upper(), source)
    else:
        raise ParseError(source, None, f"EDGE_WEIGHT_TYPE = {wtype!r} is not supported "
                                       "(EUC_2D, CEIL_2D, EXPLICIT)")
    clusters = []
    current: list[int] | None = None
    for t in sets_tokens:
        if current is None:
            current = []  # t is the set id
        elif t == -1:
            clusters.append(np.asarray([x - 1 for x in current], dtype=np.int64))
            current = None
        else:
            current.append(t)
    if current is not None:
        raise ParseError(source, None, "GTSP_SET_SECTION: the last set is not closed by -1")
    try:
        declared = int(spec["GTSP_SETS"]) if "GTSP_SETS" in spec else None
    except ValueError:
        raise ParseError(source, None, f"GTSP_SETS = {spec['GTSP_SETS']!r} is not an integer") from None
    if declared is not None and declared != len(clusters):
        raise ParseError(source, None, f"GTSP_SETS = {spec['GTSP_SETS']} but {len(clusters)} sets were read")
    return _finish(spec.get("NAME", Path(str(source)).stem), d, clusters, coords, source)
