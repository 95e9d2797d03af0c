"""TSPLIB's distance functions (EUC_2D, CEIL_2D, GEO, ATT, ...), with its nint rounding."""

from __future__ import annotations

import numpy as np

EDGE_WEIGHT_TYPES = ("EXPLICIT", "EUC_2D", "EUC_3D", "CEIL_2D", "MAN_2D", "MAN_3D", "MAX_2D", "MAX_3D", "GEO", "ATT")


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
