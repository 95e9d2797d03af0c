"""``methods()`` lists exactly the methods that accept the instance.

For one small instance of every model (the ``models`` suite in quick mode): every listed method runs
without ``UnsupportedForm``, and every installed back-end of the model's forms that is *not* listed
refuses the instance with ``UnsupportedForm`` — so the listing and the refusals agree both ways.
"""

from __future__ import annotations

import pytest

import formulations as F
from formulations.app.suites import load_suite
from solvers import UnsupportedForm, backends_for


def _one_instance_per_model():
    seen = {}
    for inst in load_suite("models", quick=True):
        seen.setdefault(type(inst.problem).__name__, inst)
    return seen


INSTANCES = _one_instance_per_model()


def test_every_model_has_an_instance():
    assert set(INSTANCES) == set(F.model_classes())


@pytest.mark.parametrize("model", sorted(INSTANCES))
def test_listed_methods_accept_the_instance(model):
    problem = INSTANCES[model].problem
    listed = problem.methods()
    assert listed, f"{model} lists no method"
    for method in listed:
        try:
            result = problem.solve(method, time_limit=2, seed=1)
        except UnsupportedForm as exc:  # pragma: no cover - the failure this test is for
            pytest.fail(f"{model}: {method!r} is listed by methods() but refuses the instance: {exc}")
        assert result.method == method or result.method is None or method in str(result.method)


@pytest.mark.parametrize("model", sorted(INSTANCES))
def test_unlisted_back_ends_refuse_the_instance(model):
    problem = INSTANCES[model].problem
    listed = problem.methods()
    for form in problem.forms():
        for backend in backends_for(form):
            if backend.name in listed:
                continue
            with pytest.raises(UnsupportedForm):
                problem.solve(backend.name, time_limit=2, seed=1)


def test_a_team_lists_no_single_salesman_back_end():
    problem = INSTANCES["MultiRobotAssignment"].problem
    assert not {"highs-bc", "mtz", "lkh", "2opt", "oropt"} & set(problem.methods())
