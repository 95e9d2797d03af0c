"""Suites: generated forms and models, folders of model files, and the public benchmark sets with their
published optima (skipped where ../shared/instances is absent)."""

from __future__ import annotations

import json

import pytest

from formulations.app.suites import known_values, load_suite, random_flow_network, random_milp, suite_names
from solvers.compare import Instance, compare


def test_forms_suite_is_seeded_and_every_answer_verifies():
    a, b = load_suite("forms", quick=True), load_suite("forms", quick=True)
    assert [i.name for i in a] == [i.name for i in b]
    assert (a[0].problem.A != b[0].problem.A).nnz == 0  # same seed, same instance
    df = compare(a, ["highs", "ssp", "2opt"], executor="inline", progress=False, time_limit=20)
    assert set(df.status) <= {"optimal", "feasible"}
    tours = df[df.instance.str.startswith("tour")]
    for name, g in tours.groupby("instance"):  # the heuristic never beats the proven optimum
        opt = g[g.method == "highs"].objective.item()
        assert (g.objective >= opt - 1e-9).all() and (g.gap_to_best >= 0).all()


def test_generators_validate_and_are_feasible():
    assert random_milp(5, 7, seed=3).num_cols == 7
    net = random_flow_network(9, seed=2)
    assert net.supply.sum() == 0 and net.is_integral()


def test_unknown_suite_and_empty_folder_are_clear_errors(tmp_path):
    with pytest.raises(ValueError, match="neither a folder nor a known suite"):
        load_suite("no-such-suite")
    with pytest.raises(ValueError, match="no \\*.json model files"):
        load_suite(tmp_path)


def test_folder_of_model_files_with_known_optimum(tmp_path):
    from formulations.app.serialize import model_to_json

    paths = pytest.importorskip("formulations.disjoint_paths", reason="needs a model family with to_dict()")
    from formulations.common.windows import random_windows

    models = [Instance(f"kpaths-k{k}", paths.KDisjointPaths.from_windows(random_windows(20, seed=k), k=k))
              for k in (1, 2)]
    for inst in models:
        doc = json.loads(model_to_json(inst.problem))
        doc["known_optimum"] = 12.5
        (tmp_path / f"{inst.name}.json").write_text(json.dumps(doc))
    suite = load_suite(tmp_path)
    assert [i.name for i in suite] == sorted(i.name for i in models)
    assert all(i.known_optimum == 12.5 for i in suite)


def test_models_suite_builds_every_family_and_each_runs():
    from solvers.compare import applicable_methods

    suite = load_suite("models", quick=True)
    if not suite:
        pytest.skip("no model family is present yet")
    methods = set()
    for inst in suite:  # per instance, its model's own first exact method and first heuristic
        own = {n: k for n, k in applicable_methods(inst.problem).items() if n in inst.problem.model_methods}
        methods |= {next((n for n, k in own.items() if k == kind), None) for kind in ("exact", "heuristic")}
    df = compare(suite, sorted(methods - {None}), time_limit=0.5, executor="inline", threads=1, progress=False)
    ran = df[df.status != "error"]  # answered, or stopped by its (short) time limit
    missing = {i.name for i in suite} - set(ran.instance)
    assert not missing, df[df.instance.isin(missing)][["instance", "method", "status", "message"]]
    assert (df.gap_to_best.dropna() >= -1e-9).all()  # no verified answer beats a proven optimum
    assert df.status.isin(["optimal", "feasible"]).sum() >= len(suite) - 1


def test_orlib_scp_4_reaches_the_published_optima(shared_instances):
    if "orlib-scp-4" not in suite_names():
        pytest.skip("orlib-scp-4 needs ../shared/instances/setcover")
    suite = load_suite("orlib-scp-4", quick=True)[:1]
    assert suite[0].known_optimum == known_values("setcover")["scp41"] == 429
    df = compare(suite, ["highs", "greedy"], time_limit=60, threads=1, progress=False)
    by = dict(zip(df.method, df.itertuples()))
    assert by["highs"].status == "optimal" and by["highs"].gap_to_known == 0
    assert by["greedy"].objective >= 429 and by["greedy"].gap_to_known == by["greedy"].gap_to_best


def test_tsplib_small_carries_the_published_optima(shared_instances):
    if "tsplib-small" not in suite_names():
        pytest.skip("tsplib-small needs ../shared/instances/tsplib and instances.tsplib")
    suite = [i for i in load_suite("tsplib-small", quick=True) if i.name == "burma14"]
    assert suite and suite[0].known_optimum == 3323
    from solvers.compare import applicable_methods

    kinds = applicable_methods(suite[0].problem)
    exact = next(m for m in ("highs-bc", "gtsp", "highs") if kinds.get(m) == "exact")
    df = compare(suite, [exact, "2opt"], time_limit=60, executor="inline", progress=False)
    by = dict(zip(df.method, df.itertuples()))
    assert by[exact].status == "optimal" and by[exact].objective == 3323 and by[exact].gap_to_known == 0
    assert by["2opt"].objective >= 3323
