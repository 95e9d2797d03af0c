"""The same comparison on a two-worker Dask LocalCluster gives the table of local processes."""

from __future__ import annotations

import pandas as pd
import pytest

from solvers.compare import compare
from solvers.compare.store import ResultStore

from .test_compare import STABLE, small_forms
from .test_compare_models import picks

distributed = pytest.importorskip("distributed", reason="dask[distributed] is not installed")


@pytest.fixture(scope="module")
def cluster():
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=50) as c:
        yield c


def test_dask_local_cluster_gives_the_local_table(cluster, tmp_path):
    probs = {**picks(2), **small_forms()}
    methods = ["highs", "cheapest", "first", "cheat"]
    local = compare(probs, methods, workers=2, progress=False)
    path = tmp_path / "dask.sqlite"
    with distributed.Client(cluster) as client:
        dask = compare(probs, methods, executor=client, store=path, progress=False)
    pd.testing.assert_frame_equal(local[STABLE], dask[STABLE])
    assert (dask[dask.method == "cheat"].status == "error").all()
    with ResultStore(path) as st:  # results land in the store
        assert len(st) == len(local)
    again = compare(probs, methods, executor=cluster.scheduler_address, store=path, progress=False)
    pd.testing.assert_frame_equal(again, dask)  # a second call finds every row stored


def test_dask_isolates_a_crashing_method(cluster):
    df = compare(picks(1), ["segfault", "cheapest"], executor=cluster, progress=False)
    by = dict(zip(df.method, df.itertuples()))
    assert by["segfault"].status == "error" and "SIGSEGV" in by["segfault"].message
    assert by["cheapest"].status == "optimal"
