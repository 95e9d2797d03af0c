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

__all__ = ["njit", "ENABLED", "HAVE_NUMBA", "COMPILE_MIN_LIMIT", "allow_compile", "compile_allowed"]

#: numba is importable
HAVE_NUMBA = numba is not None
#: the SOMs use the compiled kernels (numba present and ``NAVOPT_NO_JIT`` unset or 0)
ENABLED = HAVE_NUMBA and os.environ.get("NAVOPT_NO_JIT", "0") in ("", "0")
#: a SOM call with a shorter time limit does not start numba's first compilation (about 7 s on this
#: machine with an empty cache); it runs the plain path, which gives the same tours
COMPILE_MIN_LIMIT = 30.0

_compile_allowed = False


def allow_compile(time_limit) -> bool:
    """Called by every SOM before it builds its ring: allows the kernels' first compilation in this
    process unless the call's ``time_limit`` is below :data:`COMPILE_MIN_LIMIT`; returns whether
    compiling is allowed now.

    Examples
    --------
    >>> allow_compile(None) == ENABLED
    True
    """
    global _compile_allowed
    if ENABLED and (time_limit is None or time_limit >= COMPILE_MIN_LIMIT):
        _compile_allowed = True
    return _compile_allowed


def compile_allowed() -> bool:
    """Whether a call in this process may compile the kernels (see :func:`allow_compile`)."""
    return _compile_allowed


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
