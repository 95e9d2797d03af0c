"""Exact blossom separation (Letchford–Reinelt–Theis on a Gomory–Hu tree) against brute force over
every handle, on fractional points of the degree polytope: vertices of the 2-matching LP (odd cycles
at 1/2) mixed with tours."""

import itertools

import numpy as np
import pytest

from solvers.tours.blossoms import blossom_slack, exact_blossoms


def _edge_vector(n, u, v, pairs, value):
    x = np.zeros(u.size)
    for a, b in pairs:
        x[(min(a, b) == u) & (max(a, b) == v)] += value
    return x


def degree_point(n, rng):
    """A point of {x : x(δ(i)) = 2, 0 ≤ x ≤ 1}: a random mix of tours and Petersen-like points (two odd
    cycles at 1/2 joined by a perfect matching at 1, the spare nodes on one matching edge's path),
    relabelled at random; such mixes violate blossoms by up to 1/2, or not at all."""
    u, v = np.array(list(itertools.combinations(range(n), 2))).T
    x = np.zeros(u.size)
    w0 = rng.uniform(0.4, 1.0)
    for i, w in enumerate([w0, *((1 - w0) * rng.dirichlet([1.0, 1.0]))]):
        p = rng.permutation(n)
        if i > 0 and rng.random() < 0.5:
            x += w * _edge_vector(n, u, v, zip(p, np.roll(p, -1)), 1.0)
            continue
        k = int(rng.choice([k for k in (3, 5) if 2 * k <= n]))
        c1, c2, rest = p[:k], p[k:2 * k], p[2 * k:]
        x += w * _edge_vector(n, u, v, list(zip(c1, np.roll(c1, -1))) + list(zip(c2, np.roll(c2, -1))), 0.5)
        path = [c1[0], *rest, c2[0]]
        x += w * _edge_vector(n, u, v, list(zip(path[:-1], path[1:])) + list(zip(c1[1:], c2[1:])), 1.0)
    return u, v, np.minimum(x, 1.0)


def brute_min(n, u, v, x):
    best = np.inf
    for size in range(2, n // 2 + 1):
        for S in itertools.combinations(range(n), size):
            H = np.zeros(n, bool)
            H[list(S)] = True
            val, F = blossom_slack(H, u, v, x)
            if F.size >= 3:
                best = min(best, val)
    return best


@pytest.mark.parametrize("seed", range(30))
def test_exact_blossoms_find_the_most_violated_handle(seed):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(6, 11))
    u, v, x = degree_point(n, rng)
    best = brute_min(n, u, v, x)
    found = exact_blossoms(n, u, v, x)
    if best < 1 - 1e-5:
        assert found, (seed, best)
        H, F, rhs = found[0]
        lhs = x[H[u] & H[v]].sum() + x[F].sum()
        assert lhs > rhs + 1e-6 and F.size % 2 == 1 and F.size >= 3
        assert blossom_slack(H, u, v, x)[0] == pytest.approx(best, abs=1e-6)
    else:
        assert not found
    # every returned inequality is violated and valid for tours: a tour never violates it
    for H, F, rhs in found:
        for _ in range(20):
            tour = rng.permutation(n)
            t = np.zeros(u.size)
            for a, b in zip(tour, np.roll(tour, -1)):
                t[(np.minimum(a, b) == u) & (np.maximum(a, b) == v)] = 1
            assert t[H[u] & H[v]].sum() + t[F].sum() <= rhs + 1e-9
