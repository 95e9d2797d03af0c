"""Optional compilation of the SOMs' per-node loops with numba (the field's JIT for such loops).

:func:`njit` is ``numba.njit(cache=True)`` when numba is installed, and the identity otherwise: the
decorated functions then run as plain Python.  :data:`ENABLED` says whether the SOMs use the compiled
kernels of :mod:`formulations.som.kernels`; without numba (or with ``NAVOPT_NO_JIT=1``) they keep the
numpy/Python path of :mod:`formulations.som.paths` and :mod:`formulations.som.scalar_paths`, which
gives the same tours, more slowly.

Examples
--------
>>> @njit(cache=False)  # a doctest has no file to cache in
... def twice(x):
...     return 2.0 * x
>>> twice(1.5)
3.0
"""

from __future__ import annotations

import os

try:  # optional native package
    import numba
except ImportError:  # pragma: no cover - exercised where numba is absent
    numba = None

__all__ = ["njit", "ENABLED", "HAVE_NUMBA"]

#: numba is importable
HAVE_NUMBA = numba is not None
#: the SOMs use the compiled kernels (numba present and ``NAVOPT_NO_JIT`` unset or 0)
ENABLED = HAVE_NUMBA and os.environ.get("NAVOPT_NO_JIT", "0") in ("", "0")


def njit(func=None, **options):
    """``numba.njit(cache=True, **options)`` when numba is installed, else the function itself.

    Usable bare (``@njit``) or with options (``@njit(cache=False)``); compiled code is cached on
    disk next to the module (``__pycache__``), so only the first run on a machine compiles."""
    if func is None:
        return lambda f: njit(f, **options)
    if numba is None:
        return func
    options.setdefault("cache", True)
    return numba.njit(**options)(func)
