"""Small validators shared by the models' constructors (messages name the field and the value)."""

from __future__ import annotations

import numpy as np

__all__ = ["check_int"]


def check_int(name: str, value, minimum: int | None = None) -> int:
    """``value`` as an ``int``; ``TypeError`` if it is not an integer, ``ValueError`` below ``minimum``.

    Examples
    --------
    >>> check_int("k", 2, minimum=1)
    2
    >>> check_int("k", 0, minimum=1)
    Traceback (most recent call last):
    ...
    ValueError: k must be >= 1, got k = 0
    """
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if minimum is not None and value < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {name} = {value}")
    return int(value)
