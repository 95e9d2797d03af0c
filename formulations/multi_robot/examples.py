"""Generated instances of the multi robot family."""

from __future__ import annotations

import numpy as np

from .model import MultiRobotAssignment


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    out = []
    for s in range(2 if quick else 4):
        pts = np.random.default_rng(s).random((2 + 5 + s, 2)) * 10
        D = np.linalg.norm(pts[:, None] - pts[None], axis=-1)
        out.append((f"team-s{s}", MultiRobotAssignment(D, robots=[0, 1], goals=list(range(2, len(pts))))))
    return out
