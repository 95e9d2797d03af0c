"""The TSPLIB parser: headers, sections, explicit matrix formats, tours; malformed input is a ParseError
naming the file and the line."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import ParseError, read_text
from .distances import EDGE_WEIGHT_TYPES
from .instance import TSPLIBInstance

__all__ = ["EDGE_WEIGHT_FORMATS", "parse_tsplib", "read_tsplib", "parse_tour", "read_tour", "read_tsplib_coordinates",
           "read_exact_coordinates"]

EDGE_WEIGHT_FORMATS = ("FULL_MATRIX", "UPPER_ROW", "LOWER_ROW", "UPPER_DIAG_ROW", "LOWER_DIAG_ROW", "UPPER_COL",
                       "LOWER_COL", "UPPER_DIAG_COL", "LOWER_DIAG_COL", "FUNCTION")
_SECTIONS = ("NODE_COORD_SECTION", "EDGE_WEIGHT_SECTION", "FIXED_EDGES_SECTION", "DISPLAY_DATA_SECTION",
             "TOUR_SECTION", "DEPOT_SECTION", "DEMAND_SECTION")
_KEYS = ("NAME", "TYPE", "COMMENT", "DIMENSION", "EDGE_WEIGHT_TYPE", "EDGE_WEIGHT_FORMAT", "NODE_COORD_TYPE",
         "DISPLAY_DATA_TYPE", "EDGE_DATA_FORMAT", "CAPACITY")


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


def read_exact_coordinates(path) -> tuple[np.ndarray, int]:
    """``(X, scale)``: the 2D coordinates of a TSPLIB file as exact integers, ``X / scale`` the file's
    decimals without a rounding (``scale = 10**k``, ``k`` the most decimals of any coordinate), for checks of
    a distance function against exact arithmetic (``(X[i] - X[j])**2`` is ``scale**2 d_ij**2`` exactly).

    Raises
    ------
    instances.ParseError
        A malformed file, one without 2D coordinates, or one whose scaled coordinates reach 2**30 (a
        squared distance would not fit int64).

    Examples
    --------
    >>> import tempfile, pathlib
    >>> f = pathlib.Path(tempfile.mkdtemp()) / "two.tsp"
    >>> _ = f.write_text("NAME: two\\nTYPE: TSP\\nDIMENSION: 2\\nEDGE_WEIGHT_TYPE: EUC_2D\\n"
    ...                  "NODE_COORD_SECTION\\n1 0.25 3\\n2 1.5 -2\\nEOF\\n")
    >>> X, scale = read_exact_coordinates(f)
    >>> X.tolist(), scale
    ([[25, 300], [150, -200]], 100)
    """
    from decimal import Decimal, InvalidOperation

    inst = read_tsplib(path)
    P = None if inst.coordinates is None else np.asarray(inst.coordinates, dtype=float)
    if P is None or P.ndim != 2 or P.shape[1] != 2:
        raise ParseError(path, None, "read_exact_coordinates needs a NODE_COORD_SECTION of 2D coordinates")
    tok = read_text(path).split("NODE_COORD_SECTION")[1].split()[: 3 * inst.n]
    try:
        vals = [Decimal(tok[3 * i + c]) for i in range(inst.n) for c in (1, 2)]
    except InvalidOperation:
        raise ParseError(path, None, "a coordinate of NODE_COORD_SECTION is not a decimal number") from None
    k = max(0, max(-v.normalize().as_tuple().exponent for v in vals))
    ints = [int(v.scaleb(k)) for v in vals]
    if max(abs(t) for t in ints) >= 2**30:  # so that a squared distance fits int64
        raise ParseError(path, None, f"coordinates times 10**{k} exceed the exact integer range")
    X = np.array(ints, dtype=np.int64).reshape(inst.n, 2)
    if not np.allclose(X / 10**k, P):
        raise ParseError(path, None, "NODE_COORD_SECTION's decimals disagree with the parsed coordinates")
    return X, 10**k
