"""The maximum flows and Gomory–Hu trees of solvers.tours.flows (OR-Tools and SciPy alike) against
brute-force minimum cuts over every node subset."""

import itertools

import numpy as np
import pytest

from tests.conftest import installed


@pytest.mark.parametrize("use_ortools", [False, True] if installed("ortools") else [False])
def test_cut_graph_and_gomory_hu_tree_give_the_brute_force_minimum_cuts(use_ortools):
    """The maximum flows of the separation (OR-Tools and SciPy alike): every ``s``-``t`` value
    equals the smallest cut over all node subsets, the source side is such a cut, and the
    Gomory-Hu tree's path minimum between every two nodes is their minimum cut."""
    import solvers.tours.flows as flow

    rng = np.random.default_rng(3)
    for trial in range(6):
        n = 7
        u, v = np.triu_indices(n, 1)
        keep = rng.random(u.size) < 0.5
        u, v = u[keep], v[keep]
        w = rng.integers(1, 9, u.size)
        g = flow.CutGraph(n, np.concatenate([u, v]), np.concatenate([v, u]), np.concatenate([w, w]),
                          use_ortools=use_ortools)
        masks = [np.array([(s >> k) & 1 for k in range(n)], bool) for s in range(1, 2 ** n - 1)]
        cut = {m.tobytes(): int(w[m[u] != m[v]].sum()) for m in masks}
        for s, t in itertools.combinations(range(n), 2):
            best = min(c for m, c in zip(masks, cut.values()) if m[s] and not m[t])
            value, side = g.min_cut(s, t)
            assert value == best and side[s] and not side[t] and cut[side.tobytes()] == best
        saved, flow._HAVE_ORTOOLS = flow._HAVE_ORTOOLS, use_ortools
        try:
            tree = flow.gomory_hu_tree_cuts(n, u, v, w.astype(float))
        finally:
            flow._HAVE_ORTOOLS = saved
        assert len(tree) == n - 1
        for s, t in itertools.combinations(range(n), 2):
            best = min(c for m, c in zip(masks, cut.values()) if m[s] and not m[t])
            separating = [c for c, m in tree if m[s] != m[t]]  # the tree edges on the s-t path
            assert min(separating) == pytest.approx(best)
