"""A cooperative time bound for the long geometric stages of a method (visibility tests over millions
of segments, meshes, coverage relations) that take no time limit of their own.

:func:`solvers.solve` runs a method inside :func:`time_bound` with the end ``start + soft_bound(limit)``,
shortly before :mod:`solvers.guard` would stop the call from outside.  Long loops call
:func:`check_time` between chunks; once the end has passed it raises :class:`TimeLimitPassed`, which
``solve`` turns into ``NO_SOLUTION`` with ``termination == "time_limit"`` and the stage in the message.
So a method that ignores its limit in such a stage still answers, within the contract (limit × 1.1 + 1 s),
with a status, instead of being killed.  The exception never leaves ``solve``; without an enclosing
bound :func:`check_time` does nothing.

Examples
--------
>>> import time
>>> with time_bound(time.perf_counter() - 1.0):  # an end already passed
...     try:
...         check_time("a long loop")
...     except TimeLimitPassed as exc:
...         print(exc.stage)
a long loop
>>> check_time("outside any bound")  # no bound: nothing happens
>>> [(k.start, k.stop) for k in timed_chunks(5, 2, "a loop in chunks")]
[(0, 2), (2, 4), (4, 6)]
"""

from __future__ import annotations

import contextlib
import contextvars
import time

_END: contextvars.ContextVar[float | None] = contextvars.ContextVar("navopt_time_bound", default=None)


class TimeLimitPassed(Exception):
    """Raised by :func:`check_time` when the enclosing :func:`time_bound` has passed; ``stage`` says
    where.  Control flow inside :func:`solvers.solve`, never an outcome: it becomes a status."""

    def __init__(self, stage: str):
        super().__init__(stage)
        self.stage = stage


def soft_bound(time_limit: float) -> float:
    """Seconds after a call's start at which its stages stop: ``1.05 × limit + 0.25``, before the
    wall-clock guard's ``1.1 × limit + 1`` (:func:`solvers.guard.wall_clock_bound`), leaving the
    difference for the chunk in flight, unwinding and the answer.

    >>> soft_bound(2.0)
    2.35
    """
    return 1.05 * float(time_limit) + 0.25


@contextlib.contextmanager
def time_bound(end: float | None):
    """Run the block with :func:`check_time` raising after ``end`` (a ``time.perf_counter()`` value;
    ``None``: no bound of its own).  Nested bounds keep the earlier end."""
    outer = _END.get()
    token = _END.set(end if outer is None else outer if end is None else min(outer, end))
    try:
        yield
    finally:
        _END.reset(token)


def check_time(stage: str) -> None:
    """Raise :class:`TimeLimitPassed` (naming ``stage``) when the enclosing bound has passed."""
    end = _END.get()
    if end is not None and time.perf_counter() >= end:
        raise TimeLimitPassed(stage)


def timed_chunks(n: int, size: int, stage: str):
    """The slices ``[s, s + size)`` covering ``range(n)``, with :func:`check_time` (naming ``stage``)
    before each: a long vectorised stage in chunks that stops at the enclosing call's bound."""
    for s in range(0, n, size):
        check_time(stage)
        yield slice(s, s + size)
