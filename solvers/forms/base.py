"""The base class of the forms and the helpers every form uses."""

from __future__ import annotations

from typing import Any

import numpy as np

__all__ = ["Form", "float_vector", "objective_of"]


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
