"""The test models of the comparison tests (a module of its own, light to import in worker processes).

``PickOne`` is a real (tiny) model — pick one item of least cost, compiled to a MILP — whose extra
methods misbehave on purpose: one returns an infeasible answer, one hangs past every limit, one crashes
the interpreter with a segmentation fault, one exits, one exhausts its memory limit.
"""

from __future__ import annotations

import ctypes
import math
import os
import time
from dataclasses import dataclass

import numpy as np

from solvers import LinearProgram, Model, Result, Status, UnsupportedForm, Verdict, method


@dataclass(frozen=True, eq=False)
class PickOne(Model):
    """Choose exactly one item; the cost is the chosen item's cost."""

    costs: tuple
    delay: float = 0.0
    name: str = ""

    def __post_init__(self):
        if not self.costs or not all(math.isfinite(c) for c in self.costs):
            raise ValueError(f"costs must be finite and non-empty, got {self.costs!r}")

    def forms(self):
        return (LinearProgram,)

    def compile(self, form):
        n = len(self.costs)
        lp = LinearProgram(c=list(self.costs), A=np.ones((1, n)), row_lower=[1], row_upper=[1],
                           col_upper=np.ones(n), integrality=np.ones(n, bool))
        return lp, lambda x: int(np.argmax(np.asarray(x)))

    def verify(self, solution):
        if not isinstance(solution, int) or not 0 <= solution < len(self.costs):
            return Verdict(False, None, (f"choice {solution!r} is not an item index",))
        return Verdict(True, float(self.costs[solution]))

    @method("cheapest", kind="exact")
    def _cheapest(self, *, time_limit=None, seed=None, threads=None, **options):
        """Scan for the cheapest item (exact)."""
        time.sleep(self.delay)
        return Result(Status.OPTIMAL, solution=int(np.argmin(self.costs)))

    @method("first", kind="heuristic")
    def _first(self, *, time_limit=None, seed=None, threads=None, **options):
        """The first item (a heuristic)."""
        return Result(Status.FEASIBLE, solution=0)

    @method("random", kind="heuristic")
    def _random(self, *, time_limit=None, seed=None, threads=None, **options):
        """A random item, seeded."""
        return Result(Status.FEASIBLE, solution=int(np.random.default_rng(seed).integers(len(self.costs))))

    @method("cheat", kind="heuristic")
    def _cheat(self, *, time_limit=None, seed=None, threads=None, **options):
        """Claims an item that does not exist."""
        return Result(Status.FEASIBLE, solution=len(self.costs) + 5)

    @method("refuse", kind="heuristic")
    def _refuse(self, *, time_limit=None, seed=None, threads=None, **options):
        """Refuses instances with more than three items, as a back-end refuses a variant of its form."""
        if len(self.costs) > 3:
            raise UnsupportedForm("refuse takes at most 3 items")
        return Result(Status.FEASIBLE, solution=0)

    @method("hang", kind="heuristic")
    def _hang(self, *, time_limit=None, seed=None, threads=None, **options):
        """Ignores its time limit and never returns."""
        while True:
            time.sleep(1.0)

    @method("segfault", kind="heuristic")
    def _segfault(self, *, time_limit=None, seed=None, threads=None, **options):
        """Crashes the interpreter like a native solver bug."""
        ctypes.string_at(0)

    @method("exit", kind="heuristic")
    def _exit(self, *, time_limit=None, seed=None, threads=None, **options):
        """Ends its own process."""
        os._exit(3)

    @method("hog", kind="heuristic")
    def _hog(self, *, time_limit=None, seed=None, threads=None, **options):
        """Allocates far more memory than its limit allows."""
        blob = np.ones(2**28)  # 2 GiB
        return Result(Status.FEASIBLE, solution=int(blob[0]) - 1)


def picks(n=3, delay=0.0):
    return {f"pick{i}": PickOne(tuple(float(c) for c in np.random.default_rng(i).integers(1, 50, 4)), delay)
            for i in range(n)}


def test_pick_one_verifies_independently():
    p = PickOne((3.0, 1.0))
    assert p.verify(1) == Verdict(True, 1.0)
    assert not p.verify(2).feasible and "not an item index" in p.verify(2).violations[0]
    assert p.solve("highs").objective == 1.0
