"""Frontiers and goal candidates: frontier cells, frontiers (connected components), and the K-means
representatives of each frontier whose count follows from the sensor range.

A *frontier cell* is a known free cell with an unknown cell among its 8 neighbours; a *frontier* is
a connected (8-neighbourhood) set of frontier cells.  Each frontier of ``f`` cells is represented by
``N`` cells found by K-means on its cells, with ``D`` the sensor range in cells:

* A9 (ICRA 2011, Alg. 1): ``N = 1 + f / (2D)`` — the rounding is not stated; we round down;
* A10 (IROS 2012): ``N = 1 + ⌊f / (1.8 D) + 0.5⌋``.

Each K-means mean is moved to the nearest cell of its frontier, so every representative is a
reachable free cell.

References
----------
Faigl, thesis, A9 Algorithm 1 and A10 §III (digest §10–§11, erratum 14 on the two formulas).
"""

from __future__ import annotations

import warnings

import numpy as np
from scipy import ndimage
from scipy.cluster.vq import kmeans2

__all__ = ["frontier_cells", "frontier_components", "representative_count", "frontier_representatives",
           "REPRESENTATIVE_RULES"]

#: the two published representative-count rules
REPRESENTATIVE_RULES = ("a9", "a10")

_EIGHT = np.ones((3, 3), dtype=bool)


def frontier_cells(known_free: np.ndarray, unknown: np.ndarray) -> np.ndarray:
    """Mask of known free cells with at least one unknown 8-neighbour.

    Examples
    --------
    >>> unknown = np.zeros((3, 4), dtype=bool); unknown[:, 3] = True
    >>> known_free = ~unknown
    >>> frontier_cells(known_free, unknown).astype(int).tolist()
    [[0, 0, 1, 0], [0, 0, 1, 0], [0, 0, 1, 0]]
    """
    near_unknown = ndimage.binary_dilation(unknown, structure=_EIGHT)
    return known_free & near_unknown


def frontier_components(frontier: np.ndarray) -> list[np.ndarray]:
    """The frontiers: a list of ``(k, 2)`` arrays of (row, col) cells, one per 8-connected component
    (ordered by their first cell in row-major order)."""
    labels, count = ndimage.label(frontier, structure=_EIGHT)
    if count == 0:
        return []
    rows, cols = np.nonzero(labels)
    lab = labels[rows, cols]
    order = np.argsort(lab, kind="stable")
    splits = np.flatnonzero(np.diff(lab[order])) + 1
    return [np.stack([rows[g], cols[g]], axis=1) for g in np.split(order, splits)]


def representative_count(size: int, sensor_range: float, rule: str = "a10") -> int:
    """Number of representatives of a frontier of ``size`` cells for sensor range ``D`` cells.

    Examples
    --------
    >>> representative_count(40, 5.0, "a9"), representative_count(40, 5.0, "a10")
    (5, 5)
    >>> representative_count(3, 5.0, "a9"), representative_count(3, 5.0, "a10")
    (1, 1)
    """
    if rule == "a9":
        n = 1 + int(np.floor(size / (2.0 * sensor_range)))
    elif rule == "a10":
        n = 1 + int(np.floor(size / (1.8 * sensor_range) + 0.5))
    else:
        raise ValueError(f"rule must be one of {REPRESENTATIVE_RULES}, got {rule!r}")
    return max(1, min(n, int(size)))


def frontier_representatives(components: list[np.ndarray], sensor_range: float, rule: str = "a10",
                             seed: int | None = None) -> np.ndarray:
    """``(n, 2)`` representative cells of all frontiers (K-means per frontier, snapped to its cells).

    Examples
    --------
    >>> comp = [np.array([(0, c) for c in range(30)])]
    >>> frontier_representatives(comp, 5.0, "a9", seed=0).shape
    (4, 2)
    """
    rng = np.random.default_rng(seed)
    reps = []
    for cells in components:
        k = representative_count(len(cells), sensor_range, rule)
        if k == 1:
            centre = cells.mean(axis=0)
            reps.append(cells[np.argmin(((cells - centre) ** 2).sum(axis=1))])
            continue
        pts = cells.astype(float)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            means, _ = kmeans2(pts, k, minit="++", seed=rng)
        d = ((pts[None, :, :] - means[:, None, :]) ** 2).sum(axis=2)
        chosen = np.unique(np.argmin(d, axis=1))
        reps.extend(cells[chosen])
    if not reps:
        return np.zeros((0, 2), dtype=np.int64)
    return np.asarray(reps, dtype=np.int64)
