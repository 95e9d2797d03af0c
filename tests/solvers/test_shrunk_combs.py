"""Combs from blossoms of a shrunk support graph (solvers.tours.shrink): every cut returned is a comb
that every tour satisfies (checked over all tours of 9 nodes) and that the point violates, the shrunk
sets are tight, and a shrunk blossom's teeth expand to the whole shrunk sets."""

import itertools

import numpy as np
import pytest

from solvers.tours.shrink import path_shrinking, shrunk_combs, shrunk_support, tight_shrinking
from tests.solvers.test_exact_blossoms import degree_point


def _lhs(sets, n, u, v, x):
    total = 0.0
    for s in sets:
        m = np.zeros(n, bool)
        m[s] = True
        total += x[m[u] & m[v]].sum()
    return total


def _all_tours(n):
    """Edge-incidence vectors (over the pairs of ``itertools.combinations``) of every tour on n nodes."""
    index = {p: k for k, p in enumerate(itertools.combinations(range(n), 2))}
    rows = []
    for perm in itertools.permutations(range(1, n)):
        if perm[0] > perm[-1]:
            continue
        t = (0, *perm)
        r = np.zeros(len(index))
        for a, b in zip(t, t[1:] + t[:1]):
            r[index[(min(a, b), max(a, b))]] = 1
        rows.append(r)
    return np.array(rows)


def inflated_point(m, rng):
    """A degree point on ``m + 2`` nodes: :func:`degree_point` on ``m`` nodes with a random node ``i``
    replaced by the path ``i - m - m+1`` of x = 1 edges, ``i`` keeping edges worth 1 of its old ones and
    ``m+1`` taking the rest (one edge split between them): the tight set ``{i, m, m+1}``."""
    u, v, x = degree_point(m, rng)
    n = m + 2
    i = int(rng.integers(m))
    X = np.zeros((n, n))
    X[u, v] = x
    X = X + X.T
    nb = np.flatnonzero(X[i] > 0)
    rng.shuffle(nb)
    acc = 0.0
    for j in nb.tolist():
        move = X[i, j] if acc >= 1 else max(0.0, X[i, j] - (1 - acc))
        acc += X[i, j]
        X[i, j] -= move
        X[j, i] -= move
        X[m + 1, j] = X[j, m + 1] = move
    X[i, m] = X[m, i] = X[m, m + 1] = X[m + 1, m] = 1.0
    U, V = np.array(list(itertools.combinations(range(n), 2))).T
    return U, V, X[U, V]


TOURS9 = None


def test_shrunk_combs_are_valid_combs_violated_at_the_point():
    global TOURS9
    n = 9
    if TOURS9 is None:
        TOURS9 = _all_tours(n)
    rng = np.random.default_rng(0)
    found = 0
    for _ in range(60):
        u, v, x = inflated_point(n - 2, rng)
        deg = np.bincount(u, x, n) + np.bincount(v, x, n)
        assert np.allclose(deg, 2.0)
        labellings = [path_shrinking(n, u, v, x), tight_shrinking(n, u, v, x, max_size=4)]
        found += _check(n, u, v, x, shrunk_combs(n, u, v, x, labellings))
    assert found >= 10  # the check is not vacuous


def _check(n, u, v, x, cuts):
    for sets, rhs in cuts:
        H, teeth = sets[0], sets[1:]
        assert len(teeth) % 2 == 1 and len(teeth) >= 3
        assert np.unique(np.concatenate(teeth)).size == sum(t.size for t in teeth)  # disjoint teeth
        for T in teeth:
            assert 0 < np.isin(T, H).sum() < T.size  # each tooth meets the handle and its complement
        assert _lhs(sets, n, u, v, x) > rhs + 1e-6  # violated at x
        assert _max_over_tours(TOURS9, sets, n) <= rhs + 1e-9  # valid for every tour
    return len(cuts)


def _max_over_tours(tours, sets, n):
    """The largest left-hand side of the row over ``tours`` (incidence rows over the pairs of
    ``itertools.combinations(range(n), 2)``, the edges of the test points)."""
    u, v = np.array(list(itertools.combinations(range(n), 2))).T
    coeff = np.zeros(u.size)
    for s in sets:
        m = np.zeros(n, bool)
        m[s] = True
        coeff += m[u] & m[v]
    return (tours @ coeff).max()


@pytest.mark.parametrize("seed", range(10))
def test_tight_shrinking_shrinks_only_tight_sets(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(8, 13))
    u, v, x = degree_point(n, rng)
    labels = tight_shrinking(n, u, v, x, max_size=5)
    for c in range(labels.max() + 1):
        m = labels == c
        assert m.sum() <= 5
        assert x[m[u] != m[v]].sum() == pytest.approx(2.0, abs=1e-6)
    k, U, V, X = shrunk_support(labels, u, v, x)
    deg = np.zeros(k)
    np.add.at(deg, U, X)
    np.add.at(deg, V, X)
    assert np.allclose(deg, 2.0)  # the shrunk point still meets the degree equations


def test_the_teeth_of_a_shrunk_blossom_are_the_whole_paths():
    """Two triangles at 1/2 whose corners are joined by paths of x = 1 edges: with the paths shrunk the
    graph is the Petersen-like point, and its blossom expands to the comb whose teeth are the paths,
    violated by 1/2 like the blossom."""
    L = 4  # nodes on each joining path
    tri1, tri2 = [0, 1, 2], [3, 4, 5]
    u, v, x = [], [], []
    for a, b in itertools.combinations(tri1, 2):
        u.append(a), v.append(b), x.append(0.5)
    for a, b in itertools.combinations(tri2, 2):
        u.append(a), v.append(b), x.append(0.5)
    nxt = 6
    for a, b in zip(tri1, tri2):
        path = [a] + list(range(nxt, nxt + L)) + [b]
        nxt += L
        for p, q in itertools.pairwise(path):
            u.append(min(p, q)), v.append(max(p, q)), x.append(1.0)
    n = nxt
    u, v, x = np.array(u), np.array(v), np.array(x)
    cuts = shrunk_combs(n, u, v, x, [path_shrinking(n, u, v, x)])
    assert cuts
    sets, rhs = cuts[0]
    assert sorted(T.size for T in sets[1:]) == [L + 2] * 3
    assert _lhs(sets, n, u, v, x) == pytest.approx(rhs + 0.5)
