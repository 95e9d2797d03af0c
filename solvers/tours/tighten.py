r"""Tightening: new violated cuts from nearly tight ones, by moving single nodes in and out of their sets.

A cut of the pool in set form :math:`\sum_i x(E(S_i)) \le b` reads, under the degree equations,
:math:`\sum_i x(\delta(S_i)) \ge \mu` with :math:`\mu = 2 \sum_i |S_i| - 2b`.  Its *atoms* are the
classes of nodes with the same membership in the sets.  For an inequality valid on the graphical TSP
(every connected Eulerian spanning multigraph: subtour, blossom and comb inequalities are), moving a
node to another atom that is already present, without emptying its own, gives an inequality that is
again valid with the same :math:`\mu`: shrinking every atom of the new sets to a node turns a tour
into a connected Eulerian multigraph on the atoms, which, with one representative per old atom and
detours to the other nodes of each atom inside it, is a graphical tour of the old sets with the same
:math:`x(\delta(\cdot))` values.  :func:`tighten` makes such moves greedily, each one lowering
:math:`\sum_i x(\delta(S_i))` the most (adding ``v`` to ``S`` changes :math:`x(\delta(S))` by
:math:`2 - 2x(v : S)`, removing it by :math:`2x(v : S \setminus v) - 2`), until none lowers it;
the cut is returned when the final sum is below :math:`\mu`.

References
----------
.. [1] Applegate, Bixby, Chvátal, Cook (2006), *The Traveling Salesman Problem: A Computational
   Study*, Princeton UP, ch. 9 ("tighten": hypergraph inequalities of the same atom pattern).
.. [2] Naddef, Rinaldi (1991), "The symmetric traveling salesman polytope and its graphical
   relaxation", Math. Programming 51, 359–400 (validity on the graphical TSP).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

__all__ = ["comb_shaped", "support_matrix", "tighten"]


def support_matrix(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-9) -> sp.csc_matrix:
    """The symmetric ``n x n`` matrix of ``x`` on the edges ``u``-``v`` (CSC: a node's column is its
    neighbourhood)."""
    sup = x > tol
    a, b, w = u[sup], v[sup], x[sup]
    return sp.csc_matrix((np.concatenate([w, w]), (np.concatenate([a, b]), np.concatenate([b, a]))), shape=(n, n))


def comb_shaped(M: np.ndarray) -> bool:
    """Whether the node-by-set membership ``M`` is one set (a subtour cut) or a handle (column 0) and an
    odd number of at least three pairwise disjoint teeth, each meeting the handle and its complement:
    the cuts whose validity on the graphical TSP the moves rely on (a blossom whose teeth share a node
    is valid for tours but not of this shape, and is left alone)."""
    k = M.shape[1]
    if k == 1:
        return True
    if k < 4 or k % 2:
        return False
    H, T = M[:, 0], M[:, 1:]
    if (T.sum(axis=1) > 1).any():
        return False
    return bool((T & H[:, None]).any(axis=0).all() and (T & ~H[:, None]).any(axis=0).all())


def tighten(sets, rhs, W: sp.csc_matrix, tol: float = 1e-6, max_moves: int = 50):
    r"""The cut ``(sets, rhs)`` (rows :math:`\sum_i x(E(S_i)) \le` ``rhs``, an inequality valid on the
    graphical TSP: a subtour cut or a comb, :func:`comb_shaped`; other cuts give ``None``) tightened at
    the point whose support matrix is ``W`` (see the module doc); returns ``(sets, rhs)`` of a violated
    cut of the same atom pattern, or ``None``.

    Examples
    --------
    >>> # the tour 0-1-2-3-4-5 at x = 1: the subtour cut of {0, 1} is tight, and every move keeps it
    >>> # tight or slack
    >>> u, v = np.array([0, 1, 2, 3, 4, 0]), np.array([1, 2, 3, 4, 5, 5])
    >>> tighten([np.array([0, 1])], 1, support_matrix(6, u, v, np.ones(6))) is None
    True
    >>> # two triangles at x = 1: the subtour cut of {0, 1} is tight; with 2 moved in it is violated
    >>> u, v = np.array([0, 1, 0, 3, 4, 3]), np.array([1, 2, 2, 4, 5, 5])
    >>> sets, b = tighten([np.array([0, 1])], 1, support_matrix(6, u, v, np.ones(6)))
    >>> [s.tolist() for s in sets], b
    ([[0, 1, 2]], 2)
    """
    n = W.shape[0]
    k = len(sets)
    M = np.zeros((n, k), dtype=bool)
    for i, s in enumerate(sets):
        M[np.asarray(s, dtype=np.int64), i] = True
    if not comb_shaped(M):
        return None
    mu = 2.0 * M.sum() - 2.0 * float(rhs)
    bits = np.int64(1) << np.arange(k, dtype=np.int64)
    code = M.astype(np.int64) @ bits
    present: dict = {}
    for c in code.tolist():
        present[c] = present.get(c, 0) + 1
    XM = np.asarray(W @ M.astype(float))  # x(v : S_i)
    lhs = float(np.where(M, 2.0 - XM, 0.0).sum())  # sum_i x(delta(S_i)) = sum_{v in S_i} (2 - x(v : S_i))
    start = lhs
    for _ in range(max_moves):
        G = np.where(M, 2.0 * XM - 2.0, 2.0 - 2.0 * XM)
        flat = np.flatnonzero(G.ravel() < -tol)
        if flat.size == 0:
            break
        moved = False
        for f in flat[np.argsort(G.ravel()[flat], kind="stable")].tolist():
            node, i = divmod(f, k)
            old = int(code[node])
            new = old ^ int(bits[i])
            if present.get(new, 0) == 0 or present[old] < 2:
                continue
            col = W[:, [node]].toarray().ravel()
            XM[:, i] += -col if M[node, i] else col
            M[node, i] = not M[node, i]
            code[node] = new
            present[old] -= 1
            present[new] += 1
            lhs += float(G[node, i])
            moved = True
            break
        if not moved:
            break
    if lhs >= mu - tol or lhs >= start - tol:
        return None
    out = [np.flatnonzero(M[:, i]) for i in range(k)]
    return out, round(sum(s.size for s in out) - mu / 2)
