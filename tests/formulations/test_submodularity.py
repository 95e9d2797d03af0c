"""The empirical submodularity check of the robust placement objective (seed 001 §V): the checker on set
functions whose answer is known, and what it finds on the paper's objective."""

from __future__ import annotations

import math

import pytest

from formulations.landmark_placement import random_trajectory_scene
from formulations.landmark_placement.submodularity import submodularity_violations


class _SetFunction:
    """A plain set function exposed the way the checker reads a model (candidates + value)."""

    def __init__(self, n, f):
        self.num_candidates, self.f = n, f

    def objective_function(self):
        return self

    def value(self, A):
        return self.f(len(A))


def test_the_checker_finds_supermodular_gains_and_accepts_submodular_ones():
    bad = submodularity_violations(_SetFunction(20, lambda m: m * m), chains=200, seed=0)
    good = submodularity_violations(_SetFunction(20, math.sqrt), chains=200, seed=0)
    assert bad.violations > 0 and bad.worst > 0 and bad.examples
    assert good.violations == 0 and good.non_monotone == 0 and good.worst <= 0
    dec = submodularity_violations(_SetFunction(20, lambda m: -m), chains=50, seed=0)
    assert dec.non_monotone > 0


def test_the_objective_is_monotone_and_on_these_chains_submodular_without_missing_landmarks():
    p = random_trajectory_scene(0, spacing=3.0)
    rep = submodularity_violations(p, chains=20, seed=0)
    assert rep.non_monotone == 0
    assert rep.violations == 0, rep.examples


def test_with_a_missing_landmark_the_objective_is_not_submodular():
    """k = 1: F averages over the sets left when one landmark is missing; a second landmark makes the
    first one count (gains grow): the lazy greedy's and Wolsey's assumption fails on these scenes."""
    p = random_trajectory_scene(1, spacing=3.0, k=1)
    rep = submodularity_violations(p, chains=40, seed=1)
    assert rep.non_monotone == 0
    assert rep.violations > 0
    A, C, L, gain_a, gain_c = rep.examples[0]
    F = p.objective_function()
    assert F.value(sorted(C + [L])) - F.value(C) == pytest.approx(gain_c)
    assert gain_c > gain_a


def test_bad_arguments():
    with pytest.raises(ValueError, match="chains"):
        submodularity_violations(_SetFunction(5, math.sqrt), chains=0)
    with pytest.raises(ValueError, match="2 candidates"):
        submodularity_violations(_SetFunction(1, math.sqrt))


def test_lazy_greedy_falls_back_where_gains_grow_and_then_claims_no_wolsey_bound():
    p = random_trajectory_scene(1, spacing=3.0, k=1)
    lazy, plain = p.solve("greedy"), p.solve("greedy", lazy=False)
    assert lazy.verdict.feasible and plain.verdict.feasible
    assert lazy.raw["lazy_fallbacks"] >= 1 and lazy.bound == p.k + 1 and "not submodular" in lazy.message
    assert lazy.objective == plain.objective  # the fallback makes each such step a plain greedy step
    q = random_trajectory_scene(1, spacing=3.0, k=0)
    r = q.solve("greedy")
    assert r.raw["lazy_fallbacks"] == 0 and r.bound is not None and r.bound <= r.objective
    assert r.raw["wolsey_eq14"] is None or r.raw["wolsey_eq14"] >= 0
