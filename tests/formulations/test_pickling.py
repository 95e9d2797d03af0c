"""Models and solutions pickle at any time: before solving, after solving with every method, and the
solutions themselves (compare() sends them to worker processes; DESIGN.md, issue 14 item 1).

A cache stored on a model holds only picklable data or is dropped from the pickle
(``__getstate__``); no decode closure of ``compile()`` is ever stored on a model.
"""

from __future__ import annotations

import pickle

import pytest

from formulations.app.suites import load_suite
from solvers import solve

from ..conftest import QUICK


def _instances():
    out, seen = [], set()
    for inst in load_suite("models", quick=True):
        kind = type(inst.problem).__name__
        if QUICK and kind in seen:  # quick mode: one instance per family, every method
            continue
        seen.add(kind)
        out.append(inst)
    return out


INSTANCES = _instances()


def _roundtrip(obj):
    return pickle.loads(pickle.dumps(obj))


@pytest.mark.parametrize("inst", INSTANCES, ids=[i.name for i in INSTANCES])
def test_model_pickles_before_and_after_every_method(inst):
    p = inst.problem
    q = _roundtrip(p)
    assert type(q) is type(p)
    failures = []
    for name in p.methods():
        r = solve(p, name, time_limit=2, seed=0)
        try:
            q = _roundtrip(p)
        except Exception as exc:  # noqa: BLE001 - collect every failure with its method
            failures.append(f"model after {name!r}: {type(exc).__name__}: {exc}")
            continue
        try:
            _roundtrip(r.solution)
        except Exception as exc:  # noqa: BLE001
            failures.append(f"solution of {name!r}: {type(exc).__name__}: {exc}")
        # the unpickled model still verifies the solution the same way
        if r.solution is not None and r.status.has_solution:
            v1, v2 = p.verify(r.solution), q.verify(r.solution)
            if v1.feasible != v2.feasible:
                failures.append(f"{name!r}: unpickled model verifies differently ({v1} vs {v2})")
    assert not failures, "\n".join(failures)
