"""The paper's §7 example (Fig. 6 landmarks and costs; a path and obstacles laid out like Fig. 1)."""

from __future__ import annotations

import numpy as np

from ..common.windows import random_windows
from .model import LandmarkSelection

# ====================================================================== the paper's example
#: Fig. 6: landmark, x, y, detection cost, tracking cost
FIG6_LANDMARKS = (
    ("L1", 166, 188, 10.0, 1.0), ("L2", 210, 230, 8.0, 0.8), ("L3", 208, 120, 12.0, 1.2),
    ("L4", 256, 179, 14.0, 1.4), ("L5", 323, 115, 9.0, 0.9), ("L6", 321, 63, 7.0, 0.7),
    ("L7", 387, 180, 6.0, 0.6), ("L8", 410, 160, 15.0, 1.5), ("L9", 454, 74, 5.0, 0.5),
)


#: a path and four obstacles laid out like Fig. 1 (the paper does not give their coordinates): ours,
#: picked by a seeded random search among layouts for one whose optimal k = 2 schedule, like Fig. 8,
#: has 15 primitive intervals and tracks exactly L1, L2, L6, L7, L9
FIG1_PATH = ((140, 155.5), (206.8, 106.5), (281, 121.4), (360.7, 138.9), (470, 168))


FIG1_OBSTACLES = (
    ((289, 70.2), (309, 77.1), (303.9, 91.8), (283.9, 84.9)),
    ((207.6, 123.8), (239.4, 154.6), (224, 170.5), (192.2, 139.7)),
    ((444.3, 110.5), (413.2, 126.3), (401.2, 102.6), (432.2, 86.8)),
    ((357.3, 193.5), (351.6, 204.9), (331.7, 195), (337.3, 183.6)),
)


def paper_example(k: int = 2, tracking: str = "interval") -> LandmarkSelection:
    """The §7 example: the nine landmarks of Fig. 6 with their costs, a path and four obstacles laid
    out like Fig. 1 (their coordinates are not in the paper: these are ours), ``k = 2`` and the
    tracking cost incurred per primitive interval passed, as in §7.

    Examples
    --------
    >>> p = paper_example()
    >>> len(p.landmarks), p.k, p.tracking
    (9, 2, 'interval')
    """
    names = [row[0] for row in FIG6_LANDMARKS]
    Q = np.array([row[1:3] for row in FIG6_LANDMARKS], dtype=float)
    return LandmarkSelection.from_scene(np.array(FIG1_PATH, dtype=float), [list(o) for o in FIG1_OBSTACLES], Q, k,
                                        detection_cost=[row[3] for row in FIG6_LANDMARKS],
                                        tracking_cost=[row[4] for row in FIG6_LANDMARKS],
                                        tracking=tracking, names=names)


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    out = [("landmark-selection-paper-k2", paper_example(2))]
    for s in range(1 if quick else 3):
        w = random_windows(10 if quick else 30, length=100.0, seed=s)
        labels = sorted(set(w.landmark.tolist()))
        rng = np.random.default_rng(s)
        out.append((f"landmark-selection-s{s}", LandmarkSelection(
            w.tuples(), k=2, detection_cost={a: float(rng.integers(1, 6)) for a in labels},
            tracking_cost={a: float(rng.integers(1, 4)) / 10 for a in labels})))
    return out
