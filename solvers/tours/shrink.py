r"""Combs from blossoms of a shrunk support graph: tight sets shrunk to single nodes, the blossom
separations run on the smaller graph, its blossoms expanded back into combs.

A set ``S`` is *tight* at ``x`` when :math:`x(\delta(S)) = 2`.  Shrinking disjoint tight sets to single
nodes (edge values between two shrunk nodes added up) gives a graph whose point still satisfies the
degree equations; a blossom there with handle ``H'`` and teeth ``{A_i, B_i}`` (``A_i`` in the handle)
is, in the original graph, the comb with handle :math:`H = \bigcup_{A \in H'} A` and teeth
:math:`T_i = A_i \cup B_i` whenever the teeth are pairwise disjoint (checked), and its violation is the
same in both graphs (every :math:`x(\delta(\cdot))` of a union of shrunk nodes is computed the same
way).  This is Padberg and Rinaldi's route to combs with big teeth: the exact blossom separation of
Padberg–Rao (:func:`solvers.tours.blossoms.exact_blossoms`) and the heuristics of Padberg–Hong and
Grötschel–Holland are run on the shrunk graph.

:func:`tight_shrinking` builds the shrunk sets by the classic safe rule for subtour separation
(Padberg and Rinaldi 1990; Applegate et al. 2006, §7.1): two shrunk nodes ``A``, ``B`` with
:math:`x(A : B) = 1` are merged (then :math:`x(\delta(A \cup B)) = 2 + 2 - 2 = 2`), repeatedly, a
matching of such pairs per pass, no shrunk node above ``max_size`` nodes.

References
----------
.. [1] Padberg, Rinaldi (1990), "Facet identification for the symmetric traveling salesman polytope",
   Math. Programming 47, 219–257 (shrinking, combs from shrunk blossoms).
.. [2] Applegate, Bixby, Chvátal, Cook (2006), *The Traveling Salesman Problem: A Computational
   Study*, Princeton UP, ch. 7 (safe shrinking) and ch. 8 (combs from blossoms of a shrunk graph).
"""

from __future__ import annotations

import numpy as np
import scipy.sparse as sp

from .blossoms import exact_blossoms
from .combs import tooth_candidates, violated_combs
from .cuts import violated_blossoms, violated_blossoms_by_threshold

__all__ = ["path_shrinking", "shrunk_combs", "shrunk_support", "tight_shrinking"]


def shrunk_support(labels: np.ndarray, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-9):
    """The graph of the shrunk nodes ``labels`` (``0..k-1`` per node): ``(k, U, V, X)`` with one edge
    per pair of shrunk nodes joined in the support, :math:`X = x(A : B)`.

    Examples
    --------
    >>> k, U, V, X = shrunk_support(np.array([0, 0, 1]), np.array([0, 1, 0]), np.array([1, 2, 2]),
    ...                             np.array([1., .5, .5]))
    >>> int(k), U.tolist(), V.tolist(), X.tolist()
    (2, [0], [1], [1.0])
    """
    k = int(labels.max()) + 1 if labels.size else 0
    sup = x > tol
    a, b = labels[u[sup]], labels[v[sup]]
    cross = a != b
    lo, hi = np.minimum(a[cross], b[cross]), np.maximum(a[cross], b[cross])
    W = sp.coo_matrix((x[sup][cross], (lo, hi)), shape=(k, k)).tocsr()
    W.sum_duplicates()
    W = W.tocoo()
    return k, W.row.astype(np.int64), W.col.astype(np.int64), W.data.astype(float)


def path_shrinking(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6) -> np.ndarray:
    r"""Labels ``0..k-1`` shrinking every path ``p_0 - p_1 - ... - p_m`` of ``x_e = 1`` edges (m >= 2) to the
    edge ``p_0 - {p_1..p_m}`` (each end of a path of such edges is a tight set: :math:`x(\delta) = 2`),
    so that a blossom with that edge as a tooth is the comb with the whole path as the tooth.

    Examples
    --------
    >>> # the path 0-1-2-3 of x = 1 edges among edges of 1/2: nodes 1, 2 and 3 become one
    >>> path_shrinking(6, np.array([0, 1, 2, 3, 4, 0]), np.array([1, 2, 3, 4, 5, 5]),
    ...                np.array([1., 1., 1., .5, .5, .5])).tolist()
    [0, 1, 1, 1, 2, 3]
    """
    one = np.flatnonzero(x > 1 - tol)
    labels = np.arange(n)
    nbr = [[] for _ in range(n)]
    for a, b in zip(u[one].tolist(), v[one].tolist()):
        nbr[a].append(b)
        nbr[b].append(a)
    seen = np.zeros(n, dtype=bool)
    for s in range(n):
        if seen[s] or len(nbr[s]) != 1:
            continue
        path, prev, cur = [s], -1, s
        while True:  # walk to the other end (degree 1 in the x = 1 edges)
            nxt = [w for w in nbr[cur] if w != prev]
            if not nxt:
                break
            prev, cur = cur, nxt[0]
            path.append(cur)
        seen[path] = True
        if len(path) >= 3:
            labels[path[2:]] = path[1]
    _, labels = np.unique(labels, return_inverse=True)
    return labels


def tight_shrinking(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6,
                    max_size: int | None = None, passes: int = 60) -> np.ndarray:
    r"""Labels ``0..k-1`` of disjoint tight sets: shrunk nodes joined by :math:`x(A : B) \ge 1 - tol`
    merged pass by pass (a greedy matching of such pairs, heaviest first, each pass), none above
    ``max_size`` nodes (default ``n // 4``).

    Examples
    --------
    >>> # a path 0-1-2-3 of x = 1 edges closed by 3-0: shrinks to one node under max_size 4
    >>> tight_shrinking(4, np.array([0, 1, 2, 3]), np.array([1, 2, 3, 0]), np.ones(4), max_size=4).tolist()
    [0, 0, 0, 0]
    """
    max_size = max(2, n // 4) if max_size is None else max_size
    labels = np.arange(n)
    size = np.ones(n, dtype=np.int64)
    for _ in range(passes):
        k, U, V, X = shrunk_support(labels, u, v, x)
        ok = np.flatnonzero((X >= 1 - tol) & (size[U] + size[V] <= max_size))
        if ok.size == 0:
            break
        ok = ok[np.argsort(-X[ok], kind="stable")]
        used = np.zeros(k, dtype=bool)
        merge = np.arange(k)
        for e in ok.tolist():
            a, b = int(U[e]), int(V[e])
            if used[a] or used[b]:
                continue
            used[a] = used[b] = True
            merge[b] = a
        _, new = np.unique(merge, return_inverse=True)
        new_size = np.bincount(new, weights=size[: k], minlength=new.max() + 1).astype(np.int64)
        labels = new[labels]
        size = new_size
    _, labels = np.unique(labels, return_inverse=True)
    return labels


def _expand(order, start, handle, teeth):
    """The comb ``(sets, rhs)`` of the shrunk comb with ``handle`` and ``teeth`` (arrays of shrunk
    nodes) in the original nodes, or ``None`` when two teeth share a shrunk node; ``order`` lists the
    nodes grouped by shrunk node, shrunk node ``a`` owning ``order[start[a]:start[a + 1]]``."""
    ends = np.concatenate([np.asarray(t) for t in teeth])
    if np.unique(ends).size != ends.size:
        return None

    def members(S):
        return np.sort(np.concatenate([order[start[a]: start[a + 1]] for a in np.asarray(S).tolist()]))

    sets = [members(handle)] + [members(T) for T in teeth]
    t = len(teeth)
    rhs = sets[0].size + sum(T.size - 1 for T in sets[1:]) - (t + 1) // 2
    return sets, int(rhs)


def shrunk_combs(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, labellings, tol: float = 1e-6,
                 exact: bool = True, combs: bool = True, max_cuts: int = 50):
    r"""Violated combs ``(sets, rhs)`` (rows :math:`\sum_S x(E(S)) \le` ``rhs``) from the blossoms of
    the graph shrunk by each labelling in ``labellings`` (see the module doc): Padberg–Hong's and
    Grötschel–Holland's heuristics (when they find nothing and ``exact``: Padberg–Rao's exact
    separation) and, when ``combs``, the comb heuristic of :func:`solvers.tours.combs.violated_combs`
    with teeth from the shrunk graph's nearly tight sets.  Only combs with a shrunk node of more than
    one node are returned (the others are cuts of the unshrunk graph).

    Examples
    --------
    >>> # two triangles of 1/2, each corner joined to the other triangle by a path of two x = 1 edges:
    >>> # the paths shrink to pairs, and the blossom of the shrunk graph is a comb with teeth of 3 nodes
    >>> u = np.array([0, 1, 0, 3, 4, 3, 0, 6, 1, 7, 2, 8])
    >>> v = np.array([1, 2, 2, 4, 5, 5, 6, 3, 7, 4, 8, 5])
    >>> x = np.array([.5] * 6 + [1.0] * 6)
    >>> labels = tight_shrinking(9, u, v, x, max_size=2)
    >>> [[s.tolist() for s in sets] + [rhs] for sets, rhs in shrunk_combs(9, u, v, x, [labels])][:1]
    [[[0, 1, 2, 6, 7, 8], [0, 3, 6], [1, 4, 7], [2, 5, 8], 10]]
    """
    x = np.asarray(x, dtype=float)
    out, seen = [], set()
    for labels in labellings:
        labels = np.asarray(labels)
        counts = np.bincount(labels)
        if counts.max(initial=0) < 2:
            continue
        k, U, V, X = shrunk_support(labels, u, v, x)
        if k < 6:
            continue
        found = violated_blossoms(k, U, V, X, tol) + violated_blossoms_by_threshold(k, U, V, X, tol)
        if exact and not found:
            found = exact_blossoms(k, U, V, X, tol, max_cuts=max_cuts)
        shrunk = [([np.flatnonzero(H)] + [np.array([U[e], V[e]]) for e in np.asarray(F).tolist()]) for H, F, _ in found]
        order = np.argsort(labels, kind="stable")  # the nodes grouped by shrunk node, once per labelling
        start = np.concatenate([[0], np.cumsum(counts)])
        if combs:
            T, val = tooth_candidates(k, U, V, X)
            shrunk += [sets for sets, _ in violated_combs(k, U, V, X, T, val, tol)]
        for sets in shrunk:
            if len(sets) < 4 or all(counts[S].max() < 2 for S in sets):
                continue
            comb = _expand(order, start, sets[0], sets[1:])
            if comb is None:
                continue
            key = tuple(tuple(s.tolist()) for s in comb[0])
            if key not in seen:
                seen.add(key)
                out.append(comb)
    return out
