"""Generated instances of the disjoint paths family."""

from __future__ import annotations

from ..common.windows import random_windows
from .model import KDisjointPaths


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    return [(f"kpaths-m{m}-k{k}", KDisjointPaths.from_windows(random_windows(m, seed=k), k=k))
            for m in ((20,) if quick else (20, 60)) for k in (1, 2)]
