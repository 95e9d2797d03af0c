"""The one strict coercion layer of the models' constructors and ``verify()`` methods.

Every function takes the *field name* first and raises ``TypeError`` (wrong kind of value) or
``ValueError`` (right kind, bad value) with a message that names the field, the index and the value.
Nothing is silently coerced: ``1.7`` or ``True`` is not an index, ``'no'`` is not a boolean, ``0.3``
is not a 0/1 entry, an unknown key of a mapping is an error, and a size that would not fit in memory
is refused before anything is allocated.

Examples
--------
>>> as_indices("robots", [0, 1.7], size=3)
Traceback (most recent call last):
...
ValueError: robots[1] = 1.7 is not an integer
>>> check_bool("closed", "no")
Traceback (most recent call last):
...
TypeError: closed must be True or False, got 'no'
"""

from __future__ import annotations

import numbers
import os
from typing import Iterable, Mapping

import numpy as np
import scipy.sparse as sp

__all__ = ["check_int", "check_index", "as_indices", "as_sequence", "check_name", "check_bool", "check_number", "as_float_array",
           "as_binary_matrix", "check_keys", "check_choice", "check_memory", "memory_limit_bytes",
           "point_violations"]

GIB = float(2 ** 30)


def _is_bool(value) -> bool:
    return isinstance(value, (bool, np.bool_))


def check_int(name: str, value, minimum: int | None = None, maximum: int | None = None) -> int:
    """``value`` as an ``int``; ``TypeError`` if it is not an integer (a bool, a float with a
    fractional part, a string), ``ValueError`` outside ``[minimum, maximum]``.

    An integral float (``2.0``, as JSON may give) is accepted.

    Examples
    --------
    >>> check_int("k", 2, minimum=1)
    2
    >>> check_int("k", 0, minimum=1)
    Traceback (most recent call last):
    ...
    ValueError: k must be >= 1, got k = 0
    >>> check_int("k", 1.5)
    Traceback (most recent call last):
    ...
    TypeError: k must be an integer, got 1.5
    """
    if _is_bool(value) or not isinstance(value, (numbers.Integral, numbers.Real)) or isinstance(value, complex):
        raise TypeError(f"{name} must be an integer, got {value!r}")
    if not isinstance(value, numbers.Integral):
        v = float(value)
        if not np.isfinite(v) or v != np.floor(v) or abs(v) > 2.0 ** 53:
            raise TypeError(f"{name} must be an integer, got {value!r}")
    v = int(value)
    if minimum is not None and v < minimum:
        raise ValueError(f"{name} must be >= {minimum}, got {name} = {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {name} = {v}")
    return v


def check_index(name: str, value, size: int) -> int:
    """``value`` as an index into ``0..size-1`` (``check_int`` rules, then the range).

    Examples
    --------
    >>> check_index("source", 3, 3)
    Traceback (most recent call last):
    ...
    ValueError: source = 3 is outside 0..2
    """
    v = check_int(name, value)
    if not 0 <= v < size:
        raise ValueError(f"{name} = {v} is outside 0..{size - 1}")
    return v


def as_indices(name: str, values, size: int | None = None, *, distinct: bool = False) -> np.ndarray:
    """A 1-D ``int64`` array of indices; every entry integral (not a bool), in ``0..size-1``.

    Examples
    --------
    >>> as_indices("chosen", [2, 0], size=3).tolist()
    [2, 0]
    >>> as_indices("chosen", [0, True], size=3)
    Traceback (most recent call last):
    ...
    TypeError: chosen[1] = True is a boolean, not an index
    >>> as_indices("chosen", [0, 5], size=3)
    Traceback (most recent call last):
    ...
    ValueError: chosen[1] = 5 is outside 0..2
    """
    if isinstance(values, (str, bytes)):
        raise TypeError(f"{name} must be a sequence of integers, got {values!r}")
    if isinstance(values, np.ndarray):
        if values.ndim > 1:
            raise ValueError(f"{name} must be a flat sequence of integers, got shape {values.shape}")
        seq = values.ravel()
    else:
        try:
            seq = list(values)
        except TypeError:
            raise TypeError(f"{name} must be a sequence of integers, got {values!r}") from None
    arr = np.asarray(seq, dtype=object) if not isinstance(seq, np.ndarray) else seq
    if isinstance(arr, np.ndarray) and arr.dtype.kind in "iu":
        out = arr.astype(np.int64)
    else:
        if isinstance(arr, np.ndarray) and arr.dtype == bool and arr.size:
            raise TypeError(f"{name}[0] = {bool(arr[0])} is a boolean, not an index")
        out = np.empty(len(arr), dtype=np.int64)
        for i, v in enumerate(arr):
            if isinstance(v, np.generic):
                v = v.item()
            if _is_bool(v):
                raise TypeError(f"{name}[{i}] = {v!r} is a boolean, not an index")
            if isinstance(v, numbers.Integral):
                if not -2 ** 62 <= int(v) <= 2 ** 62:
                    raise ValueError(f"{name}[{i}] = {v!r} is outside any index range")
                out[i] = int(v)
                continue
            if isinstance(v, numbers.Real) and not isinstance(v, complex):
                f = float(v)
                if np.isfinite(f) and f == np.floor(f) and abs(f) <= 2.0 ** 53:
                    out[i] = int(f)
                    continue
                raise ValueError(f"{name}[{i}] = {v!r} is not an integer")
            raise TypeError(f"{name}[{i}] = {v!r} is not an integer")
    if size is not None and out.size:
        bad = np.flatnonzero((out < 0) | (out >= size))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"{name}[{i}] = {out[i]} is outside 0..{size - 1}")
    if distinct and np.unique(out).size != out.size:
        vals, counts = np.unique(out, return_counts=True)
        raise ValueError(f"{name} must be distinct, {int(vals[counts > 1][0])} appears twice")
    return out


def as_sequence(name: str, value, *, allow_none: bool = False) -> tuple | None:
    """``tuple(value)`` of an iterable that is not a string; anything else is a ``TypeError`` naming
    the field (``'float' object is not iterable`` names nothing).

    Examples
    --------
    >>> as_sequence("regions", 1.7)
    Traceback (most recent call last):
    ...
    TypeError: regions must be a sequence, got 1.7
    """
    if value is None and allow_none:
        return None
    if isinstance(value, (str, bytes, dict)) or not hasattr(value, "__iter__"):
        raise TypeError(f"{name} must be a sequence, got {value!r}")
    try:
        return tuple(value)
    except TypeError as exc:
        raise TypeError(f"{name} must be a sequence ({exc})") from None


def check_name(value, field: str = "name") -> str:
    """A label must be a string."""
    if not isinstance(value, str):
        raise TypeError(f"{field} must be a string, got {value!r}")
    return value


def check_bool(name: str, value) -> bool:
    """``value`` if it is ``True``/``False`` (or a numpy bool); anything else is a ``TypeError``.

    Examples
    --------
    >>> check_bool("closed", np.True_)
    True
    >>> check_bool("closed", 1)
    Traceback (most recent call last):
    ...
    TypeError: closed must be True or False, got 1
    """
    if not _is_bool(value):
        raise TypeError(f"{name} must be True or False, got {value!r}")
    return bool(value)


def check_number(name: str, value, *, minimum: float | None = None, maximum: float | None = None,
                 strict_minimum: bool = False, allow_inf: bool = False) -> float:
    """``value`` as a finite ``float`` (not a bool, not a string) within the given bounds.

    Examples
    --------
    >>> check_number("visibility_range", 0.0, minimum=0.0, strict_minimum=True)
    Traceback (most recent call last):
    ...
    ValueError: visibility_range must be > 0.0, got visibility_range = 0.0
    >>> check_number("radius", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: radius must be a finite number, got radius = nan
    """
    if _is_bool(value) or not isinstance(value, numbers.Real):
        if isinstance(value, np.ndarray) and value.ndim == 0 and value.dtype.kind in "iuf":
            value = value.item()
        else:
            raise TypeError(f"{name} must be a number, got {value!r}")
    v = float(value)
    if np.isnan(v) or (np.isinf(v) and not allow_inf):
        raise ValueError(f"{name} must be a finite number, got {name} = {v}")
    if minimum is not None and (v <= minimum if strict_minimum else v < minimum):
        raise ValueError(f"{name} must be {'>' if strict_minimum else '>='} {minimum}, got {name} = {v}")
    if maximum is not None and v > maximum:
        raise ValueError(f"{name} must be <= {maximum}, got {name} = {v}")
    return v


def as_float_array(name: str, value, *, ndim: int | None = None, shape: tuple | None = None,
                   finite: bool = True, allow_inf: bool = False, nonnegative: bool = False,
                   max_abs: float | None = None) -> np.ndarray:
    """A float array of ``value`` (a copy), every entry checked; messages name the first bad index.

    ``shape`` may hold ``None`` for a free dimension.  ``max_abs`` rejects magnitudes (e.g. ``1e308``
    coordinates whose distances overflow).

    Examples
    --------
    >>> as_float_array("costs", [1, float("nan")])
    Traceback (most recent call last):
    ...
    ValueError: costs[1] = nan is not finite
    >>> as_float_array("points", [[0, 0, 0]], shape=(None, 2))
    Traceback (most recent call last):
    ...
    ValueError: points must have shape (n, 2), got (1, 3)
    """
    if isinstance(value, (str, bytes)) or _is_bool(value):
        raise TypeError(f"{name} must be numbers, got {value!r}")
    if isinstance(value, np.ndarray) and value.dtype == bool:
        raise TypeError(f"{name} must be numbers, got a boolean array")
    try:
        arr = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise TypeError(f"{name} must be an array of numbers ({exc})") from None
    if ndim is not None and arr.ndim != ndim:
        raise ValueError(f"{name} must be {ndim}-dimensional, got shape {arr.shape}")
    if shape is not None:
        if arr.ndim != len(shape) or any(s is not None and s != a for s, a in zip(shape, arr.shape)):
            want = "(" + ", ".join("n" if s is None else str(s) for s in shape) + ")"
            raise ValueError(f"{name} must have shape {want}, got {arr.shape}")
    if finite or allow_inf:
        bad = np.isnan(arr) if allow_inf else ~np.isfinite(arr)
        if bad.any():
            idx = tuple(int(i) for i in np.argwhere(bad)[0])
            raise ValueError(f"{name}{list(idx)} = {arr[idx]} is not finite")
    if nonnegative and (arr < 0).any():
        idx = tuple(int(i) for i in np.argwhere(arr < 0)[0])
        raise ValueError(f"{name}{list(idx)} = {arr[idx]} is negative")
    if max_abs is not None:
        big = np.abs(arr) > max_abs
        if big.any():
            idx = tuple(int(i) for i in np.argwhere(big)[0])
            raise ValueError(f"{name}{list(idx)} = {arr[idx]} exceeds {max_abs:g} in magnitude")
    return arr


def as_binary_matrix(name: str, value, *, columns: int | None = None) -> sp.csr_matrix:
    """A 0/1 ``csr_matrix`` (float data, all ones) of a sparse or dense 0/1 / boolean matrix.

    Sparse input stays sparse; a dense boolean matrix is converted through its non-zeros only
    (no dense float copy).  Any entry other than 0/1/True/False is a ``ValueError`` naming it.

    Examples
    --------
    >>> as_binary_matrix("coverage", [[1, 0], [0, 1]]).nnz
    2
    >>> as_binary_matrix("coverage", [[-1, 1], [-1, 0]])
    Traceback (most recent call last):
    ...
    ValueError: coverage[0, 0] = -1.0 is not 0 or 1
    """
    if sp.issparse(value):
        A = sp.csr_matrix(value)
        if A.ndim != 2:
            raise ValueError(f"{name} must be 2-dimensional, got shape {A.shape}")
        if A.dtype.kind == "b":
            A = A.astype(np.float64)
        elif A.dtype.kind not in "iuf":
            raise TypeError(f"{name} must hold 0/1 entries, got dtype {A.dtype}")
        A = A.astype(np.float64, copy=True)
        A.sum_duplicates()
        bad = np.flatnonzero((A.data != 0) & (A.data != 1))
        if bad.size:
            k = int(bad[0])
            row = int(np.searchsorted(A.indptr, k, side="right") - 1)
            raise ValueError(f"{name}[{row}, {int(A.indices[k])}] = {A.data[k]} is not 0 or 1")
        A.eliminate_zeros()
    else:
        if isinstance(value, np.ndarray):
            arr = value
        else:
            try:
                arr = np.asarray(value)
            except ValueError as exc:
                raise ValueError(f"{name} must be a rectangular matrix ({exc})") from None
        if arr.ndim == 1 and arr.size:
            arr = arr[None, :]
        if arr.ndim != 2:
            raise ValueError(f"{name} must be 2-dimensional, got shape {arr.shape}")
        if arr.dtype.kind == "b":
            r, c = np.nonzero(arr)
        elif arr.dtype.kind in "iuf":
            bad = (arr != 0) & (arr != 1)
            if bad.any():
                i, j = (int(v) for v in np.argwhere(bad)[0])
                raise ValueError(f"{name}[{i}, {j}] = {float(arr[i, j])} is not 0 or 1")
            r, c = np.nonzero(arr)
        else:
            raise TypeError(f"{name} must hold 0/1 or boolean entries, got dtype {arr.dtype}")
        A = sp.csr_matrix((np.ones(r.size), (r, c)), shape=arr.shape)
    if columns is not None and A.shape[1] != columns:
        raise ValueError(f"{name} has {A.shape[1]} columns, expected {columns}")
    return A


def check_keys(name: str, mapping: Mapping, allowed: Iterable) -> None:
    """Every key of ``mapping`` must be in ``allowed`` (unknown keys are a ``ValueError``).

    Examples
    --------
    >>> check_keys("detection_cost", {"A": 1, "ZZ": 0}, ["A", "B"])
    Traceback (most recent call last):
    ...
    ValueError: detection_cost has the unknown key 'ZZ' (known: 'A', 'B')
    """
    if not isinstance(mapping, Mapping):
        raise TypeError(f"{name} must be a mapping, got {type(mapping).__name__}")
    allowed = list(allowed)
    known = set(allowed)
    for k in mapping:
        if k not in known:
            shown = ", ".join(repr(a) for a in allowed[:10]) + (", ..." if len(allowed) > 10 else "")
            raise ValueError(f"{name} has the unknown key {k!r} (known: {shown})")


def check_choice(name: str, value, choices: Iterable) -> object:
    """``value`` if it is one of ``choices``, else a ``ValueError`` listing them."""
    choices = tuple(choices)
    try:
        ok = value in choices
    except TypeError:
        ok = False
    if not ok:
        raise ValueError(f"{name} must be one of {choices}, got {value!r}")
    return value


def memory_limit_bytes() -> float:
    """The memory a single method may allocate: ``$NAVOPT_MEMORY_LIMIT_GIB`` if set, else 80 % of the
    machine's available memory (``MemAvailable``), else 8 GiB."""
    env = os.environ.get("NAVOPT_MEMORY_LIMIT_GIB")
    if env:
        try:
            return float(env) * GIB
        except ValueError:
            pass
    try:
        with open("/proc/meminfo") as fh:
            for line in fh:
                if line.startswith("MemAvailable:"):
                    return 0.8 * float(line.split()[1]) * 1024
    except OSError:
        pass
    return 8 * GIB


def check_memory(what: str, n: int, bytes_needed: float, limit: float | None = None) -> None:
    """Refuse early (``ValueError``) when ``bytes_needed`` exceeds the memory limit.

    Examples
    --------
    >>> check_memory("MultiGoalTour", 60_000, 8 * 60_000.0 ** 2 * 2, limit=2 ** 30)
    Traceback (most recent call last):
    ...
    ValueError: MultiGoalTour: too large for this method: n = 60000, needs ≈ 53.6 GiB (limit 1.0 GiB)
    """
    lim = memory_limit_bytes() if limit is None else float(limit)
    if bytes_needed > lim:
        raise ValueError(f"{what}: too large for this method: n = {n}, needs ≈ {bytes_needed / GIB:.1f} GiB "
                         f"(limit {lim / GIB:.1f} GiB)")


def point_violations(name: str, points, *, max_abs: float = 1e150) -> list[str]:
    """Violations (strings) of a point array in a solution: wrong shape, non-finite or absurdly large
    coordinates.  Used by ``verify()`` so that a NaN or ``1e308`` vertex is a violation, not an
    objective of NaN or inf.

    Examples
    --------
    >>> point_violations("route", [[0, 0], [float("nan"), 1]])
    ['route[1] = [nan, 1.0] is not finite']
    """
    try:
        P = np.asarray(points, dtype=float)
    except (TypeError, ValueError):
        return [f"{name} is not an array of numbers"]
    if P.ndim != 2 or P.shape[0] == 0:
        return [f"{name} must be a non-empty (n, d) array of points, got shape {P.shape}"]
    bad = ~np.isfinite(P).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        return [f"{name}[{i}] = {P[i].tolist()} is not finite"]
    big = (np.abs(P) > max_abs).any(axis=1)
    if big.any():
        i = int(np.flatnonzero(big)[0])
        return [f"{name}[{i}] = {P[i].tolist()} exceeds {max_abs:g} in magnitude"]
    return []
