"""Generated instances of the set cover family."""

from __future__ import annotations

import numpy as np

from .model import SetCoverPlacement


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    out = []
    for s in range(2 if quick else 4):
        rng = np.random.default_rng(s)
        n, m = 15 + 5 * s, 20 + 5 * s
        covers = [sorted(set(rng.choice(n, size=rng.integers(2, 5), replace=False).tolist())) for _ in range(m)]
        out.append((f"setcover-s{s}", SetCoverPlacement.from_sets(rng.integers(1, 10, n).astype(float), covers)))
    return out
