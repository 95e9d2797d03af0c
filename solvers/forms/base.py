"""The base class of the forms and the helpers every form uses."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["Form", "float_vector", "objective_of", "distance_matrix"]


def float_vector(name: str, value: Any, n: int, default: float | None = None) -> np.ndarray:
    """``value`` as a float vector of length ``n`` (a scalar is broadcast, ``None`` takes ``default``);
    a wrong shape or a NaN entry is a ValueError naming ``name`` and the index."""
    if value is None:
        if default is None:
            raise ValueError(f"{name} is required")
        return np.full(n, float(default))
    arr = np.asarray(value, dtype=float)
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must have shape ({n},), got {arr.shape}")
    if np.isnan(arr).any():
        bad = int(np.flatnonzero(np.isnan(arr))[0])
        raise ValueError(f"{name}[{bad}] is NaN")
    return arr


class Form:
    """Marker base class of the intermediate forms."""
    #: short name used by the registry and in error messages
    form_name = "form"


def objective_of(form: Form, solution: Any) -> float:
    """The objective of a raw solution of a form."""
    fn = getattr(form, "solution_objective", None) or getattr(form, "objective", None)
    if fn is None:
        raise TypeError(f"form {type(form).__name__} defines no solution_objective()")
    return fn(solution)


def distance_matrix(name: str, value: Any) -> np.ndarray:
    """``value`` as a read-only, non-empty square float matrix with a zero diagonal and finite, non-negative
    entries; errors name ``name`` and the offending entry (the distances of the tour forms).

    Examples
    --------
    >>> distance_matrix("distances", [[0, 2], [1, 5]]).tolist()
    [[0.0, 2.0], [1.0, 0.0]]
    """
    try:
        d = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be a numeric square matrix: {exc}") from None
    if d.ndim != 2 or d.shape[0] != d.shape[1] or d.shape[0] == 0:
        raise ValueError(f"{name} must be a non-empty square matrix, got shape {d.shape}")
    np.fill_diagonal(d, 0.0)
    if not np.isfinite(d).all():
        i, j = np.argwhere(~np.isfinite(d))[0]
        raise ValueError(f"{name}[{i}, {j}] = {d[i, j]} is not finite")
    if (d < 0).any():
        i, j = np.argwhere(d < 0)[0]
        raise ValueError(f"{name}[{i}, {j}] = {d[i, j]} is negative")
    d.setflags(write=False)
    return d
