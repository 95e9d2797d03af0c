"""Writers of TSPLIB instance and tour files."""

from __future__ import annotations

from pathlib import Path
from typing import Sequence

import numpy as np

from .distances import tsplib_distances
from .instance import TSPLIBInstance
from .parser import EDGE_WEIGHT_FORMATS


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
    >>> from instances.tsplib import read_tsplib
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
