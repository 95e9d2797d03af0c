"""Tightening (solvers.tours.tighten): from random combs and subtour cuts, and from violated blossoms
with two nodes moved (same atoms), on fractional degree points, every cut returned is violated at the
point, keeps the atom pattern of the cut it came from, and holds for every tour of 9 nodes."""

import numpy as np

from solvers.tours.blossoms import exact_blossoms
from solvers.tours.tighten import comb_shaped, support_matrix, tighten
from tests.solvers.test_exact_blossoms import degree_point
from tests.solvers.test_shrunk_combs import _all_tours, _lhs, _max_over_tours, inflated_point


def _random_comb(n, rng):
    """A comb on ``n`` nodes: a handle and three disjoint teeth, each meeting it and its complement."""
    p = rng.permutation(n)
    h = int(rng.integers(3, n - 3))
    H, out = p[:h], p[h:]
    teeth = []
    for j in range(3):
        inside = [H[j]] + ([H[3 + j]] if h > 3 + j and rng.random() < 0.3 else [])
        outside = [out[j]] + ([out[3 + j]] if out.size > 3 + j and rng.random() < 0.3 else [])
        teeth.append(np.array(inside + outside))
    sets = [np.sort(H)] + teeth
    rhs = h + sum(t.size - 1 for t in teeth) - 2
    return sets, rhs


def _perturbed_blossom(n, u, v, x, rng):
    """A violated blossom of the point (exact separation) with two random nodes moved to other atoms that
    are present (each keeping its own atom nonempty): a cut of the same pattern, usually not violated."""
    found = exact_blossoms(n, u, v, x)
    if not found:
        return None
    H, F, _ = found[0]
    sets = [np.flatnonzero(H)] + [np.array([u[e], v[e]]) for e in F]
    M = np.zeros((n, len(sets)), bool)
    for i, s in enumerate(sets):
        M[s, i] = True
    for _ in range(2):
        code = M.astype(int) @ (1 << np.arange(len(sets)))
        node = int(rng.integers(n))
        others = [c for c in set(code.tolist()) if c != code[node]]
        if (code == code[node]).sum() < 2 or not others:
            continue
        new = int(rng.choice(others))
        M[node] = [(new >> i) & 1 for i in range(len(sets))]
    sets = [np.flatnonzero(M[:, i]) for i in range(len(sets))]
    return sets, int(M.sum() - (3 * len(F) + 1) / 2)


def _atoms(sets, n):
    M = np.zeros((n, len(sets)), bool)
    for i, s in enumerate(sets):
        M[s, i] = True
    return set((M.astype(int) @ (1 << np.arange(len(sets)))).tolist())


def test_tightened_cuts_are_violated_valid_and_of_the_same_pattern():
    n = 9
    tours = _all_tours(n)
    rng = np.random.default_rng(5)
    found = 0
    for trial in range(300):
        u, v, x = (degree_point(n, rng) if trial % 2 else inflated_point(n - 2, rng))
        W = support_matrix(n, u, v, x)
        r = rng.random()
        if r < 0.2:
            S = rng.choice(n, size=int(rng.integers(2, n - 1)), replace=False)
            cut = ([np.sort(S)], S.size - 1)
        elif r < 0.4:
            cut = _random_comb(n, rng)
        else:
            cut = _perturbed_blossom(n, u, v, x, rng)
            if cut is None:
                continue
        got = tighten(*cut, W)
        if got is None:
            continue
        sets, rhs = got
        found += 1
        assert _lhs(sets, n, u, v, x) > rhs + 1e-6  # violated
        assert _atoms(sets, n) == _atoms(cut[0], n)
        assert _max_over_tours(tours, sets, n) <= rhs + 1e-9  # valid for every tour
    assert found >= 15, found  # not vacuous (24 of the 300 trials)


def test_only_subtour_cuts_and_combs_are_tightened():
    """A blossom whose two teeth share a node is valid for tours but not a comb: tightening leaves it
    alone (its moves rely on validity on the graphical TSP), and so it does with an even tooth count."""
    u = np.array([0, 1, 0, 3, 4, 3, 0, 1, 2])
    v = np.array([1, 2, 2, 4, 5, 5, 3, 4, 5])
    W = support_matrix(6, u, v, np.array([.5] * 6 + [1.0] * 3))
    H = np.array([0, 1, 2])
    assert tighten([H, np.array([0, 3]), np.array([0, 4]), np.array([2, 5])], 4, W) is None
    assert tighten([H, np.array([0, 3]), np.array([1, 4])], 4, W) is None
    M = np.zeros((6, 4), bool)
    for i, s in enumerate([H, [0, 3], [1, 4], [2, 5]]):
        M[s, i] = True
    assert comb_shaped(M) and comb_shaped(M[:, :1]) and not comb_shaped(M[:, :3])
