"""Generated instances of the watchman family."""

from __future__ import annotations

from ..geometry.polygon_map import two_holes_map
from .model import WatchmanRoute


def suite_examples(quick: bool) -> list[tuple[str, object]]:
    """Seeded generated instances of this family for :func:`solvers.compare` and ``navopt demo``
    (``quick``: fewer and smaller)."""
    import math


    ranges = (math.inf,) if quick else (math.inf, 4.0)
    return [(f"watchman-d{'inf' if math.isinf(d) else f'{d:g}'}", WatchmanRoute(two_holes_map(), d)) for d in ranges]
