"""TSPLIB95 reader and writer: ``.tsp`` / ``.atsp`` problems and ``.tour`` / ``.opt.tour`` tours.

Supported: the specification part (``NAME``, ``TYPE`` TSP/ATSP/TOUR, ``COMMENT``, ``DIMENSION``,
``EDGE_WEIGHT_TYPE``, ``EDGE_WEIGHT_FORMAT``, ``NODE_COORD_TYPE``, ``DISPLAY_DATA_TYPE``), and the
sections ``NODE_COORD_SECTION``, ``EDGE_WEIGHT_SECTION`` (every ``EDGE_WEIGHT_FORMAT``:
``FULL_MATRIX``, ``UPPER_ROW``, ``LOWER_ROW``, ``UPPER_DIAG_ROW``, ``LOWER_DIAG_ROW`` and their
``_COL`` forms), ``FIXED_EDGES_SECTION``, ``DISPLAY_DATA_SECTION``, ``TOUR_SECTION`` and ``EOF``.

Distances follow TSPLIB95 §2 exactly, with ``nint(x) = int(x + 0.5)``:

* ``EUC_2D`` / ``EUC_3D``: ``nint(sqrt(dx² + dy² [+ dz²]))``; ``CEIL_2D``: ``ceil(sqrt(dx² + dy²))``;
  ``MAN_2D/3D``: ``nint(|dx| + |dy| [+ |dz|])``; ``MAX_2D/3D``: ``max(nint(|dx|), nint(|dy|) [, ...])``;
* ``ATT`` (pseudo-Euclidean): ``r = sqrt((dx² + dy²) / 10)``, ``t = nint(r)``, ``t + 1`` if ``t < r`` else ``t``;
* ``GEO``: degrees truncated, ``lat = π (deg + 5 (x - deg) / 3) / 180`` with ``π = 3.141592``,
  ``d = int(RRR · acos(½((1 + q1) q2 - (1 - q1) q3)) + 1)`` with ``#: reference optima computed for a different edge-weight type than some copies of the file declare
_REFERENCE_EDGE_WEIGHT_TYPE = {"dsj1000": "EUC_2D"}
#: reference values that are Hamiltonian-path lengths, leaving out the fixed edges' lengths
_REFERENCE_WITHOUT_FIXED_EDGES = {"linhp318"}
RRR = 6378.388``,
  ``q1 = cos(lon_i - lon_j)``, ``q2 = cos(lat_i - lat_j)``, ``q3 = cos(lat_i + lat_j)``.

Malformed files raise :class:`instances.ParseError` naming the file and the line.

References
----------
.. [1] G. Reinelt (1995), "TSPLIB 95", Universität Heidelberg (the format and distance functions).

Examples
--------
>>> import io
>>> text = '''NAME : tiny
... TYPE : TSP
... DIMENSION : 3
... EDGE_WEIGHT_TYPE : EUC_2D
... NODE_COORD_SECTION
... 1 0 0
... 2 3 4
... 3 0 4
... EOF
... '''
>>> inst = parse_tsplib(text, path="tiny.tsp")
>>> inst.distance_matrix().tolist()
[[0, 5, 4], [5, 0, 3], [4, 3, 0]]
>>> inst.tour_length([0, 1, 2])
12
"""

from __future__ import annotations

import csv
from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from solvers.forms import TourProblem

from . import ParseError, read_text, shared_instances_dir

__all__ = ["TSPLIBInstance", "read_tsplib", "parse_tsplib", "read_tour", "parse_tour", "write_tsplib", "write_tour",
           "tsplib_distances", "known_optimum", "tsplib_instances", "EDGE_WEIGHT_FORMATS", "EDGE_WEIGHT_TYPES", "read_tsplib_coordinates", "mtsp_known_values"]

EDGE_WEIGHT_TYPES = ("EXPLICIT", "EUC_2D", "EUC_3D", "CEIL_2D", "MAN_2D", "MAN_3D", "MAX_2D", "MAX_3D", "GEO", "ATT")
EDGE_WEIGHT_FORMATS = ("FULL_MATRIX", "UPPER_ROW", "LOWER_ROW", "UPPER_DIAG_ROW", "LOWER_DIAG_ROW", "UPPER_COL",
                       "LOWER_COL", "UPPER_DIAG_COL", "LOWER_DIAG_COL", "FUNCTION")
_SECTIONS = ("NODE_COORD_SECTION", "EDGE_WEIGHT_SECTION", "FIXED_EDGES_SECTION", "DISPLAY_DATA_SECTION",
             "TOUR_SECTION", "DEPOT_SECTION", "DEMAND_SECTION")
_KEYS = ("NAME", "TYPE", "COMMENT", "DIMENSION", "EDGE_WEIGHT_TYPE", "EDGE_WEIGHT_FORMAT", "NODE_COORD_TYPE",
         "DISPLAY_DATA_TYPE", "EDGE_DATA_FORMAT", "CAPACITY")
#: reference optima computed for a different edge-weight type than some copies of the file declare
_REFERENCE_EDGE_WEIGHT_TYPE = {"dsj1000": "EUC_2D"}
#: reference values that are Hamiltonian-path lengths, leaving out the fixed edges' lengths
_REFERENCE_WITHOUT_FIXED_EDGES = {"linhp318"}
RRR = 6378.388
PI = 3.141592


def _nint(x):
    return np.floor(np.asarray(x, dtype=float) + 0.5).astype(np.int64)


def _geo_radians(c: np.ndarray) -> np.ndarray:
    deg = np.trunc(c)
    return PI * (deg + 5.0 * (c - deg) / 3.0) / 180.0


def tsplib_distances(coords: np.ndarray, edge_weight_type: str) -> np.ndarray:
    """The TSPLIB distance matrix (int64) of ``coords`` for a coordinate ``edge_weight_type``.

    Examples
    --------
    >>> tsplib_distances(np.array([[0, 0], [3, 4]]), "ATT").tolist()
    [[0, 2], [2, 0]]
    >>> tsplib_distances(np.array([[0.0, 0.0], [1.1, 0.0]]), "CEIL_2D").tolist()
    [[0, 2], [2, 0]]
    """
    c = np.asarray(coords, dtype=float)
    t = edge_weight_type.upper()
    if t == "GEO":
        lat, lon = _geo_radians(c[:, 0]), _geo_radians(c[:, 1])
        q1 = np.cos(lon[:, None] - lon[None, :])
        q2 = np.cos(lat[:, None] - lat[None, :])
        q3 = np.cos(lat[:, None] + lat[None, :])
        arg = np.clip(0.5 * ((1.0 + q1) * q2 - (1.0 - q1) * q3), -1.0, 1.0)
        d = (RRR * np.arccos(arg) + 1.0).astype(np.int64)
        np.fill_diagonal(d, 0)
        return d
    diff = c[:, None, :] - c[None, :, :]
    if t in ("EUC_2D", "EUC_3D"):
        d = _nint(np.sqrt((diff ** 2).sum(-1)))
    elif t == "CEIL_2D":
        d = np.ceil(np.sqrt((diff ** 2).sum(-1))).astype(np.int64)
    elif t in ("MAN_2D", "MAN_3D"):
        d = _nint(np.abs(diff).sum(-1))
    elif t in ("MAX_2D", "MAX_3D"):
        d = _nint(np.abs(diff)).max(-1)
    elif t == "ATT":
        r = np.sqrt((diff ** 2).sum(-1) / 10.0)
        tt = _nint(r)
        d = np.where(tt < r, tt + 1, tt)
    else:
        raise ValueError(f"edge_weight_type {edge_weight_type!r} is not a coordinate type; known: "
                         f"{', '.join(EDGE_WEIGHT_TYPES[1:])}")
    np.fill_diagonal(d, 0)
    return d.astype(np.int64)


@dataclass(frozen=True, eq=False)
class TSPLIBInstance:
    """A parsed TSPLIB problem.

    Attributes
    ----------
    name, type, comment : str
        From the specification part (``type`` is ``TSP``, ``ATSP``, ...).
    dimension : int
        Number of nodes ``n``; nodes are 0-based here (TSPLIB's are 1-based).
    edge_weight_type, edge_weight_format : str
        As in the file (``edge_weight_format`` is ``""`` when absent).
    coordinates : ndarray, shape (n, 2 or 3) or None
        ``NODE_COORD_SECTION`` (in node order).
    display_coordinates : ndarray or None
        ``DISPLAY_DATA_SECTION`` (drawing positions for explicit instances).
    weights : ndarray, shape (n, n) or None
        The full matrix of an ``EXPLICIT`` instance.
    fixed_edges : tuple of (int, int)
        ``FIXED_EDGES_SECTION`` (0-based).
    path : str
        The file read ("" when parsed from text).
    """
    name: str
    type: str
    dimension: int
    edge_weight_type: str
    edge_weight_format: str = ""
    comment: str = ""
    coordinates: np.ndarray | None = None
    display_coordinates: np.ndarray | None = None
    weights: np.ndarray | None = None
    fixed_edges: tuple[tuple[int, int], ...] = ()
    path: str = ""
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        """Number of nodes."""
        return self.dimension

    def distance_matrix(self) -> np.ndarray:
        """The ``(n, n)`` int64 distance matrix with TSPLIB's rounding (computed once)."""
        if "d" not in self._cache:
            if self.edge_weight_type == "EXPLICIT":
                d = np.array(self.weights, dtype=np.int64)
            else:
                d = tsplib_distances(self.coordinates, self.edge_weight_type)
            d.setflags(write=False)
            self._cache["d"] = d
        return self._cache["d"]

    def tour_length(self, order: Sequence[int]) -> int:
        """Length of the closed tour ``order`` (0-based nodes)."""
        o = np.asarray(order, dtype=np.int64)
        d = self.distance_matrix()
        return int(d[o, np.roll(o, -1)].sum())

    @property
    def plot_coordinates(self) -> np.ndarray | None:
        """Coordinates to draw with: node coordinates, else display data, else None."""
        return self.coordinates if self.coordinates is not None else self.display_coordinates

    @property
    def key(self) -> str:
        """The instance's name for reference tables: the file's stem (``linhp318``'s ``NAME`` is
        ``lin318``), else ``NAME`` without a ``.tsp`` suffix."""
        if self.path:
            return Path(self.path).name.split(".")[0]
        return self.name.split(".")[0]

    @property
    def known_optimum(self) -> int | None:
        """The proven optimum from ``bestSolutions.txt`` beside the file or ``known_values.csv``;
        None when unknown, or when the reference value is for another ``EDGE_WEIGHT_TYPE`` than the
        file's (the shared ``dsj1000.tsp`` says ``CEIL_2D``, its reference 18659688 is ``EUC_2D``)."""
        ref_type = _REFERENCE_EDGE_WEIGHT_TYPE.get(self.key)
        if ref_type is not None and ref_type != self.edge_weight_type:
            return None
        return known_optimum(self.key, Path(self.path).parent if self.path else None)

    @property
    def optimal_tour_length(self) -> int | None:
        """The length of an optimal closed tour: :attr:`known_optimum`, plus the fixed edges' lengths
        where the reference value leaves them out (``linhp318``'s 41345 is the Hamiltonian path
        between the ends of its fixed edge, whose length 3869 it does not count: tours are 45214)."""
        opt = self.known_optimum
        if opt is None or self.key not in _REFERENCE_WITHOUT_FIXED_EDGES:
            return opt
        d = self.distance_matrix()
        return opt + int(sum(d[a, b] for a, b in self.fixed_edges))

    def to_tour_problem(self):
        """The :class:`solvers.TourProblem` of this instance (fixed edges included)."""
        return TourProblem(self.distance_matrix(), fixed_edges=self.fixed_edges or None)


class _Lines:
    """Tokens of a file with their line numbers, for error messages."""

    def __init__(self, text: str, path: str):
        self.path = path
        self.lines = text.splitlines()
        self.tokens = len(text.split())
        self.i = 0

    def error(self, message: str, line: int | None = None):
        return ParseError(self.path, self.i if line is None else line, message)


def _numbers(lines: _Lines, count: int, what: str, cast=float) -> list:
    """Read ``count`` numbers from the following lines (across line breaks)."""
    out: list = []
    while len(out) < count:
        if lines.i >= len(lines.lines):
            raise lines.error(f"{what}: expected {count} numbers, found {len(out)} before the end of the file")
        raw = lines.lines[lines.i].strip()
        lines.i += 1
        if not raw:
            continue
        if raw.upper() == "EOF" or raw.split(":")[0].strip().upper() in _SECTIONS + _KEYS:
            raise lines.error(f"{what}: expected {count} numbers, found {len(out)} before {raw!r}")
        for tok in raw.split():
            try:
                out.append(cast(tok))
            except ValueError:
                raise lines.error(f"{what}: {tok!r} is not a number") from None
    if len(out) > count:
        raise lines.error(f"{what}: {len(out) - count} numbers too many")
    return out


def _section_until_minus_one(lines: _Lines, what: str) -> list[int]:
    out: list[int] = []
    while lines.i < len(lines.lines):
        raw = lines.lines[lines.i].strip()
        if raw.upper() == "EOF" or (raw and raw.split(":")[0].strip().upper() in _SECTIONS + _KEYS):
            return out
        lines.i += 1
        for tok in raw.split():
            try:
                v = int(tok)
            except ValueError:
                raise lines.error(f"{what}: {tok!r} is not an integer") from None
            if v == -1:
                return out
            out.append(v)
    return out


def _matrix_from_format(values: np.ndarray, n: int, fmt: str, lines: _Lines, line: int) -> np.ndarray:
    """The full matrix from the numbers of an ``EDGE_WEIGHT_SECTION`` in format ``fmt``."""
    W = np.zeros((n, n), dtype=np.int64)
    if fmt == "FULL_MATRIX":
        return values.reshape(n, n)
    # column forms equal row forms of the transposed triangle
    alias = {"LOWER_COL": "UPPER_ROW", "UPPER_COL": "LOWER_ROW", "LOWER_DIAG_COL": "UPPER_DIAG_ROW",
             "UPPER_DIAG_COL": "LOWER_DIAG_ROW"}
    f = alias.get(fmt, fmt)
    if f == "UPPER_ROW":
        i, j = np.triu_indices(n, 1)
    elif f == "LOWER_ROW":
        i, j = np.tril_indices(n, -1)
    elif f == "UPPER_DIAG_ROW":
        i, j = np.triu_indices(n, 0)
    elif f == "LOWER_DIAG_ROW":
        i, j = np.tril_indices(n, 0)
    else:
        raise lines.error(f"EDGE_WEIGHT_FORMAT {fmt!r} is not one of {', '.join(EDGE_WEIGHT_FORMATS)}", line)
    W[i, j] = values
    W[j, i] = values
    return W


def _expected_count(n: int, fmt: str) -> int | None:
    return {"FULL_MATRIX": n * n, "UPPER_ROW": n * (n - 1) // 2, "LOWER_ROW": n * (n - 1) // 2,
            "UPPER_COL": n * (n - 1) // 2, "LOWER_COL": n * (n - 1) // 2, "UPPER_DIAG_ROW": n * (n + 1) // 2,
            "LOWER_DIAG_ROW": n * (n + 1) // 2, "UPPER_DIAG_COL": n * (n + 1) // 2,
            "LOWER_DIAG_COL": n * (n + 1) // 2}.get(fmt)


def parse_tsplib(text: str, path: str = "<string>") -> TSPLIBInstance:
    """Parse the text of a TSPLIB ``.tsp`` / ``.atsp`` file (see the module doc).

    Raises
    ------
    ParseError
        A missing or bad ``DIMENSION``, an unknown ``EDGE_WEIGHT_TYPE`` / ``EDGE_WEIGHT_FORMAT``, a
        non-number, too few or too many numbers, a missing section; the message names file and line.
    """
    L = _Lines(text, str(path))
    spec: dict[str, str] = {}
    spec_line: dict[str, int] = {}
    coords = display = weights = None
    fixed: list[int] = []
    while L.i < len(L.lines):
        raw = L.lines[L.i].strip()
        L.i += 1
        if not raw:
            continue
        if raw.upper() == "EOF":
            break
        key, sep, value = raw.partition(":")
        key = key.strip().upper()
        if key in _SECTIONS:
            if "DIMENSION" not in spec:
                raise L.error(f"{key} before DIMENSION")
            n = _dimension(spec, spec_line, L)
            if key == "NODE_COORD_SECTION" or key == "DISPLAY_DATA_SECTION":
                width = 4 if spec.get("NODE_COORD_TYPE", "").upper() == "THREED_COORDS" or \
                    spec.get("EDGE_WEIGHT_TYPE", "").upper().endswith("3D") else 3
                if key == "DISPLAY_DATA_SECTION":
                    width = 3
                start_line = L.i + 1
                vals = np.array(_numbers(L, n * width, key), dtype=float).reshape(n, width)
                _check_magnitude(vals[:, 1:], key, L, start_line, width)
                if not np.array_equal(vals[:, 0], np.round(vals[:, 0])):
                    r = int(np.flatnonzero(vals[:, 0] != np.round(vals[:, 0]))[0])
                    raise L.error(f"{key}: node id {float(vals[r, 0])!r} is not an integer", start_line + r)
                ids = vals[:, 0].astype(np.int64)
                if not np.array_equal(np.sort(ids), np.arange(1, n + 1)):
                    raise L.error(f"{key}: node ids must be 1..{n} once each", start_line)
                arr = np.empty((n, width - 1))
                arr[ids - 1] = vals[:, 1:]
                if key == "NODE_COORD_SECTION":
                    coords = arr
                else:
                    display = arr
            elif key == "EDGE_WEIGHT_SECTION":
                fmt = spec.get("EDGE_WEIGHT_FORMAT", "FULL_MATRIX").upper()
                count = _expected_count(n, fmt)
                if count is None:
                    raise L.error(f"EDGE_WEIGHT_FORMAT {fmt!r} is not one of {', '.join(EDGE_WEIGHT_FORMATS)}",
                                  spec_line.get("EDGE_WEIGHT_FORMAT"))
                start_line = L.i
                vals = np.array(_numbers(L, count, key, cast=_int_or_float), dtype=float)
                _check_magnitude(vals, key, L, start_line, None)
                if np.array_equal(vals, np.round(vals)):
                    vals = vals.astype(np.int64)
                weights = _matrix_from_format(vals, n, fmt, L, start_line)
            elif key == "FIXED_EDGES_SECTION":
                start_line = L.i
                fixed = _section_until_minus_one(L, key)
                if len(fixed) % 2:
                    raise L.error("FIXED_EDGES_SECTION: an odd number of node ids", start_line)
                if fixed and (min(fixed) < 1 or max(fixed) > n):
                    raise L.error(f"FIXED_EDGES_SECTION: node ids must be in 1..{n}", start_line)
            else:
                _section_until_minus_one(L, key)
            continue
        if not sep:
            raise L.error(f"expected 'KEY : value' or a section name, got {raw!r}")
        if key not in _KEYS:
            raise L.error(f"unknown specification keyword {key!r}")
        spec[key] = value.strip()
        spec_line[key] = L.i
        if key == "EDGE_WEIGHT_FORMAT" and spec[key].upper() not in EDGE_WEIGHT_FORMATS:
            raise L.error(f"EDGE_WEIGHT_FORMAT {spec[key]!r} is not one of {', '.join(EDGE_WEIGHT_FORMATS)}")
    if "DIMENSION" not in spec:
        raise L.error("no DIMENSION", None)
    n = _dimension(spec, spec_line, L)
    ewt = spec.get("EDGE_WEIGHT_TYPE", "").upper()
    if ewt not in EDGE_WEIGHT_TYPES:
        raise L.error(f"EDGE_WEIGHT_TYPE {ewt or '(missing)'!r} is not one of {', '.join(EDGE_WEIGHT_TYPES)}",
                      spec_line.get("EDGE_WEIGHT_TYPE"))
    if ewt == "EXPLICIT" and weights is None:
        raise L.error("EDGE_WEIGHT_TYPE is EXPLICIT but there is no EDGE_WEIGHT_SECTION", None)
    if ewt != "EXPLICIT" and coords is None:
        raise L.error(f"EDGE_WEIGHT_TYPE is {ewt} but there is no NODE_COORD_SECTION", None)
    fe = tuple((fixed[k] - 1, fixed[k + 1] - 1) for k in range(0, len(fixed), 2))
    name = spec.get("NAME", Path(str(path)).name.split(".")[0])
    for suffix in (".tsp", ".atsp"):
        name = name[: -len(suffix)] if name.lower().endswith(suffix) else name
    return TSPLIBInstance(name=name, type=spec.get("TYPE", "TSP"),
                          dimension=n, edge_weight_type=ewt, edge_weight_format=spec.get("EDGE_WEIGHT_FORMAT", ""),
                          comment=spec.get("COMMENT", ""), coordinates=coords, display_coordinates=display,
                          weights=weights, fixed_edges=fe, path=str(path) if path != "<string>" else "")


def _int_or_float(tok: str):
    try:
        return int(tok)
    except ValueError:
        return float(tok)


#: largest coordinate or weight magnitude: TSPLIB distances are int64 (``nint``), so larger values
#: (1e308, inf) would overflow into garbage such as -9223372036854775808
MAX_MAGNITUDE = 1e15


def _check_magnitude(vals: np.ndarray, key: str, L: _Lines, start_line: int, width: int | None) -> None:
    bad = ~np.isfinite(vals) | (np.abs(np.nan_to_num(vals, nan=0.0)) > MAX_MAGNITUDE)
    if bad.any():
        k = int(np.flatnonzero(bad.ravel())[0])
        v = float(vals.ravel()[k])
        what = "not finite" if not np.isfinite(v) else f"larger than {MAX_MAGNITUDE:g} in magnitude"
        raise L.error(f"{key}: value {v!r} is {what}", start_line + (k // (width - 1) if width else 0))


def _dimension(spec, spec_line, L) -> int:
    try:
        n = int(spec["DIMENSION"])
    except ValueError:
        raise L.error(f"DIMENSION {spec['DIMENSION']!r} is not an integer", spec_line["DIMENSION"]) from None
    if n < 2:
        raise L.error(f"DIMENSION {n} is below 2", spec_line["DIMENSION"])
    if n > L.tokens:  # every section holds at least one number per node: refuse before allocating
        raise L.error(f"DIMENSION {n} exceeds the {L.tokens} numbers in the file", spec_line["DIMENSION"])
    return n


def read_tsplib(path) -> TSPLIBInstance:
    """Read a TSPLIB problem file.

    Examples
    --------
    >>> from instances import shared_instances_dir
    >>> d = shared_instances_dir()
    >>> inst = read_tsplib(d / "tsplib" / "burma14.tsp") if d else None
    >>> (inst.n, inst.edge_weight_type, inst.known_optimum) if inst else (14, 'GEO', 3323)
    (14, 'GEO', 3323)
    """
    p = Path(path)
    try:
        text = read_text(p)
    except OSError as exc:
        raise ParseError(p, None, f"cannot read: {exc.strerror}") from None
    return parse_tsplib(text, str(p))


def parse_tour(text: str, path: str = "<string>", dimension: int | None = None) -> list[int]:
    """The 0-based node order in the ``TOUR_SECTION`` of a TSPLIB tour file.

    Raises
    ------
    ParseError
        No ``TOUR_SECTION``, a non-integer, or not a permutation of ``1..DIMENSION``.
    """
    L = _Lines(text, str(path))
    dim = dimension
    while L.i < len(L.lines):
        raw = L.lines[L.i].strip()
        L.i += 1
        key, sep, value = raw.partition(":")
        key = key.strip().upper()
        if key == "DIMENSION" and sep:
            try:
                dim = int(value)
            except ValueError:
                raise L.error(f"DIMENSION {value.strip()!r} is not an integer") from None
        elif key == "TOUR_SECTION":
            start = L.i
            nodes = _section_until_minus_one(L, key)
            if dim is not None and sorted(nodes) != list(range(1, dim + 1)):
                raise L.error(f"TOUR_SECTION is not a permutation of 1..{dim}", start)
            if dim is None and sorted(nodes) != list(range(1, len(nodes) + 1)):
                raise L.error("TOUR_SECTION is not a permutation of 1..n", start)
            return [v - 1 for v in nodes]
    raise L.error("no TOUR_SECTION", None)


def read_tour(path, dimension: int | None = None) -> list[int]:
    """Read a TSPLIB ``.tour`` / ``.opt.tour`` file: the 0-based node order."""
    p = Path(path)
    try:
        text = read_text(p)
    except OSError as exc:
        raise ParseError(p, None, f"cannot read: {exc.strerror}") from None
    return parse_tour(text, str(p), dimension)


def write_tour(path, order: Sequence[int], name: str = "", comment: str = "") -> None:
    """Write a 0-based node order as a TSPLIB tour file (1-based ids, ``-1``, ``EOF``)."""
    o = [int(v) + 1 for v in order]
    lines = [f"NAME : {name or Path(str(path)).name}", "TYPE : TOUR"]
    if comment:
        lines.append(f"COMMENT : {comment}")
    lines += [f"DIMENSION : {len(o)}", "TOUR_SECTION", *map(str, o), "-1", "EOF"]
    Path(path).write_text("\n".join(lines) + "\n")


def write_tsplib(path, instance: TSPLIBInstance | None = None, *, distances=None, coordinates=None,
                 edge_weight_type: str | None = None, edge_weight_format: str = "FULL_MATRIX", name: str = "",
                 comment: str = "", fixed_edges=()) -> None:
    """Write a TSPLIB problem file: an instance as read, or a matrix (``EXPLICIT`` in any
    ``edge_weight_format``, integer entries), or coordinates with a coordinate ``edge_weight_type``.

    Examples
    --------
    >>> import tempfile, os
    >>> f = os.path.join(tempfile.mkdtemp(), "m.tsp")
    >>> write_tsplib(f, distances=[[0, 2, 3], [2, 0, 4], [3, 4, 0]], edge_weight_format="UPPER_ROW")
    >>> read_tsplib(f).distance_matrix().tolist()
    [[0, 2, 3], [2, 0, 4], [3, 4, 0]]
    """
    if instance is not None:
        name = name or instance.name
        comment = comment or instance.comment
        fixed_edges = fixed_edges or instance.fixed_edges
        if instance.edge_weight_type == "EXPLICIT":
            distances = instance.distance_matrix()
            edge_weight_format = instance.edge_weight_format or "FULL_MATRIX"
        else:
            coordinates = instance.coordinates
            edge_weight_type = instance.edge_weight_type
    if distances is not None:
        W = np.asarray(distances)
        if not np.array_equal(W, np.round(W)):
            raise ValueError("distances: TSPLIB EXPLICIT weights must be integers (scale them first)")
        W = W.astype(np.int64)
        n = W.shape[0]
        sym = np.array_equal(W, W.T)
        fmt = edge_weight_format.upper()
        if not sym and fmt != "FULL_MATRIX":
            raise ValueError(f"edge_weight_format {fmt!r} needs a symmetric matrix")
        lines = [f"NAME : {name or Path(str(path)).stem}", f"TYPE : {'TSP' if sym else 'ATSP'}"]
        if comment:
            lines.append(f"COMMENT : {comment}")
        lines += [f"DIMENSION : {n}", "EDGE_WEIGHT_TYPE : EXPLICIT", f"EDGE_WEIGHT_FORMAT : {fmt}"]
        body = []
        if fmt == "FULL_MATRIX":
            body = [" ".join(map(str, row)) for row in W.tolist()]
        else:
            alias = {"LOWER_COL": "UPPER_ROW", "UPPER_COL": "LOWER_ROW", "LOWER_DIAG_COL": "UPPER_DIAG_ROW",
                     "UPPER_DIAG_COL": "LOWER_DIAG_ROW"}
            f = alias.get(fmt, fmt)
            for i in range(n):
                if f == "UPPER_ROW":
                    row = W[i, i + 1:]
                elif f == "LOWER_ROW":
                    row = W[i, :i]
                elif f == "UPPER_DIAG_ROW":
                    row = W[i, i:]
                elif f == "LOWER_DIAG_ROW":
                    row = W[i, :i + 1]
                else:
                    raise ValueError(f"edge_weight_format {fmt!r} is not one of {', '.join(EDGE_WEIGHT_FORMATS)}")
                if row.size:
                    body.append(" ".join(map(str, row.tolist())))
        fixed_lines = _fixed_lines(fixed_edges)
        lines += fixed_lines + ["EDGE_WEIGHT_SECTION"] + body + ["EOF"]
    else:
        if coordinates is None or edge_weight_type is None:
            raise ValueError("write_tsplib needs an instance, distances, or coordinates with edge_weight_type")
        C = np.asarray(coordinates, dtype=float)
        t = edge_weight_type.upper()
        tsplib_distances(C[:2], t)  # validates the type
        lines = [f"NAME : {name or Path(str(path)).stem}", "TYPE : TSP"]
        if comment:
            lines.append(f"COMMENT : {comment}")
        lines += [f"DIMENSION : {C.shape[0]}", f"EDGE_WEIGHT_TYPE : {t}"] + _fixed_lines(fixed_edges)
        lines.append("NODE_COORD_SECTION")
        lines += [f"{i + 1} " + " ".join(repr(float(v)) if not float(v).is_integer() else str(int(v)) for v in row)
                  for i, row in enumerate(C)]
        lines.append("EOF")
    Path(path).write_text("\n".join(lines) + "\n")


def _fixed_lines(fixed_edges) -> list[str]:
    if not fixed_edges:
        return []
    return ["FIXED_EDGES_SECTION"] + [f"{a + 1} {b + 1}" for a, b in fixed_edges] + ["-1"]


def known_optimum(name: str, folder=None) -> int | None:
    """The proven optimum of TSPLIB instance ``name``: ``bestSolutions.txt`` in ``folder`` (default
    the shared ``tsplib`` folder), else ``known_values.csv`` of the shared instances; None if unknown.

    Examples
    --------
    >>> known_optimum("berlin52") in (7542, None)
    True
    """
    table = _known_table(str(folder) if folder is not None else None)
    return table.get(name)


_KNOWN: dict[str | None, dict[str, int]] = {}


def _known_table(folder: str | None) -> dict[str, int]:
    if folder in _KNOWN:
        return _KNOWN[folder]
    out: dict[str, int] = {}
    base = shared_instances_dir()
    candidates = []
    if base is not None:
        candidates.append(base / "known_values.csv")
    paths = [Path(folder) / "bestSolutions.txt"] if folder else []
    if base is not None:
        paths.append(base / "tsplib" / "bestSolutions.txt")
    for c in candidates:
        if c.is_file():
            with c.open() as fh:
                for row in csv.DictReader(fh):
                    if row.get("dataset") == "tsplib" and row.get("status") == "optimal":
                        try:
                            out[row["instance"]] = int(float(row["value"]))
                        except (KeyError, ValueError):
                            pass
    for p in paths[::-1]:
        if p.is_file():
            for line in p.read_text().splitlines():
                k, sep, v = line.partition(":")
                if sep and v.strip().split()[0].isdigit():
                    out[k.strip()] = int(v.strip().split()[0])
    _KNOWN[folder] = out
    return out


def tsplib_instances(max_n: int | None = None, folder=None) -> list[Path]:
    """The ``.tsp`` files of the shared TSPLIB folder (or ``folder``) with ``DIMENSION <= max_n``,
    smallest first; empty when the folder is absent."""
    if folder is None:
        base = shared_instances_dir()
        if base is None:
            return []
        folder = base / "tsplib"
    out = []
    for p in Path(folder).glob("*.tsp"):
        n = None
        with p.open() as fh:
            for line in fh:
                k, _, v = line.partition(":")
                if k.strip().upper() == "DIMENSION":
                    n = int(v)
                    break
        if n is not None and (max_n is None or n <= max_n):
            out.append((n, p.name, p))
    return [p for _, _, p in sorted(out)]


def read_tsplib_coordinates(path) -> tuple[str, np.ndarray]:
    """``(name, coordinates)`` of a TSPLIB ``EUC_2D`` file (the mTSP benchmarks use unrounded
    Euclidean distances of these coordinates), read by :func:`instances.tsplib.read_tsplib`.

    Raises
    ------
    instances.ParseError
        A malformed file, or one that is not ``EUC_2D``.
    """
    inst = read_tsplib(path)
    if inst.edge_weight_type != "EUC_2D" or inst.coordinates is None:
        raise ParseError(path, None, f"EDGE_WEIGHT_TYPE {inst.edge_weight_type} is not supported (only EUC_2D)")
    return inst.name, np.asarray(inst.coordinates, dtype=float)[:, :2]


def mtsp_known_values(path) -> list[dict]:
    """Rows of ``known_values.csv`` with ``dataset = mtsp``: instance, salesmen, objective, value,
    optimal (True where the best-known value is proven optimal)."""
    import csv

    out = []
    with open(path, newline="") as f:
        for row in csv.DictReader(f):
            if row["dataset"] != "mtsp":
                continue
            inst, _, msal = row["instance"].rpartition("-m")
            objective = "minmax" if row["variant"].startswith("MINMAX") else "minsum"
            out.append({"instance": inst, "salesmen": int(msal), "objective": objective,
                        "variant": row["variant"], "value": float(row["value"]),
                        "optimal": row["status"].startswith("optimal")})
    return out
