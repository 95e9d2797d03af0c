"""Tours from edge sets and the separation of tour inequalities.

* :func:`tour_from_edges` / :func:`edge_components` extract a tour or its subtours from an edge set;
* :func:`violated_subtours` separates subtour-elimination constraints: connected components of the
  support graph, and on a connected fractional point the phase cuts of Stoer–Wagner's minimum-cut
  algorithm (Padberg & Rinaldi's shrinking of ``x_e = 1`` edges first);
* :func:`violated_blossoms` separates blossom inequalities (Padberg & Hong's odd-component heuristic),
  :func:`violated_blossoms_by_threshold` with Grötschel & Holland's thresholds and best teeth.

References
----------
.. [1] Dantzig, Fulkerson, Johnson (1954), "Solution of a large-scale traveling-salesman problem".
.. [2] Padberg, Rinaldi (1991), "A branch-and-cut algorithm for the resolution of large-scale
   symmetric traveling salesman problems", SIAM Review 33(1) (shrinking, min-cut separation).
.. [3] Stoer, Wagner (1997), "A simple min-cut algorithm", J. ACM 44(4).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components

__all__ = ["tour_edges", "edge_components", "tour_from_edges", "stoer_wagner_phase_cuts", "violated_subtours",
           "violated_blossoms", "violated_blossoms_by_threshold", "threshold_handles"]


def tour_edges(order: Sequence[int]) -> np.ndarray:
    """The ``(n, 2)`` array of consecutive pairs of a closed order (last back to first)."""
    o = np.asarray(order, dtype=np.int64)
    return np.column_stack([o, np.roll(o, -1)])


def edge_components(n: int, u: np.ndarray, v: np.ndarray) -> tuple[int, np.ndarray]:
    """Connected components ``(count, label per node)`` of the undirected graph with edges ``u[k]-v[k]``."""
    g = sp.coo_matrix((np.ones(len(u)), (np.asarray(u), np.asarray(v))), shape=(n, n))
    return connected_components(g, directed=False)


def tour_from_edges(n: int, u: Sequence[int], v: Sequence[int]) -> list[int] | None:
    """The closed order of nodes ``0..n-1`` when edges ``u[k]-v[k]`` form one Hamiltonian cycle, else None.

    Examples
    --------
    >>> tour_from_edges(4, [0, 2, 1, 3], [1, 3, 2, 0])
    [0, 1, 2, 3]
    >>> tour_from_edges(4, [0, 1, 2, 3], [1, 0, 3, 2]) is None
    True
    """
    u = np.asarray(u, dtype=np.int64)
    v = np.asarray(v, dtype=np.int64)
    if len(u) != n or n < 2:
        return None
    if n == 2:
        return [0, 1] if sorted([*u, *v]) == [0, 0, 1, 1] else None
    deg = np.bincount(np.concatenate([u, v]), minlength=n)
    if (deg != 2).any():
        return None
    nbr = [[] for _ in range(n)]
    for a, b in zip(u.tolist(), v.tolist()):
        nbr[a].append(b)
        nbr[b].append(a)
    order = [0]
    prev, cur = -1, 0
    for _ in range(n - 1):
        a, b = nbr[cur]
        nxt = b if a == prev else a
        prev, cur = cur, nxt
        if cur == 0:
            return None
        order.append(cur)
    return order if 0 in nbr[cur] else None




def stoer_wagner_phase_cuts(W: np.ndarray, threshold: float) -> list[np.ndarray]:
    """Every "cut of the phase" of Stoer–Wagner with weight below ``threshold``, as boolean node masks.

    ``W`` is a dense symmetric non-negative weight matrix.  Each phase of Stoer & Wagner's algorithm
    [3]_ yields a cut (the last-added merged vertex against the rest); the global minimum cut is the
    lightest of them.  Returning all light ones gives many violated subtour constraints per round.
    Each phase is one maximum-adjacency ordering, vectorised over the remaining vertices.
    """
    W = np.array(W, dtype=float)
    k = W.shape[0]
    members = np.eye(k, dtype=bool)
    active = np.ones(k, dtype=bool)
    cuts: list[np.ndarray] = []
    seen: set[bytes] = set()
    for _ in range(k - 1):
        idx = np.flatnonzero(active)
        a = idx[0]
        key = W[a].copy()
        key[~active] = -np.inf  # stays -inf: W is finite
        key[a] = -np.inf
        prev = a
        last = a
        for _step in range(len(idx) - 1):
            v = int(key.argmax())
            prev, last = last, v
            cut_value = key[v]
            key += W[v]
            key[v] = -np.inf
        s, t = prev, last
        if cut_value < threshold:
            mask = members[t].copy()
            if mask.sum() * 2 > k:
                mask = ~mask
            b = mask.tobytes()
            if b not in seen:
                seen.add(b)
                cuts.append(mask)
        W[s] += W[t]
        W[:, s] += W[:, t]
        W[s, s] = 0.0
        W[t] = 0.0
        W[:, t] = 0.0
        members[s] |= members[t]
        active[t] = False
    return cuts


def violated_subtours(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6,
                      max_cuts: int = 200) -> list[np.ndarray]:
    """Node sets ``S`` whose subtour constraint :math:`x(\\delta(S)) \\ge 2` is violated at ``x``.

    First the connected components of the support graph (each violates its constraint with
    :math:`x(\\delta(S)) = 0`); when the support is connected, edges with ``x_e = 1`` are shrunk
    (Padberg & Rinaldi [2]_) and the light phase cuts of Stoer–Wagner on the shrunk graph are
    returned.  Each set is given as a boolean mask over the nodes, the smaller side of its cut.

    Examples
    --------
    >>> u, v = np.array([0, 1, 2, 3, 4, 5]), np.array([1, 2, 0, 4, 5, 3])
    >>> [m.nonzero()[0].tolist() for m in violated_subtours(6, u, v, np.ones(6))]
    [[0, 1, 2], [3, 4, 5]]
    """
    x = np.asarray(x, dtype=float)
    sup = x > tol
    count, labels = edge_components(n, u[sup], v[sup])
    if count > 1:
        masks = [labels == c for c in range(count)]
        masks = [m if 2 * m.sum() <= n else ~m for m in masks]
        return masks[:max_cuts]
    one = x > 1 - tol
    cnt1, lab1 = edge_components(n, u[one], v[one])
    W = np.zeros((cnt1, cnt1))
    a, b = lab1[u[sup]], lab1[v[sup]]
    keep = a != b
    np.add.at(W, (a[keep], b[keep]), x[sup][keep])
    W = W + W.T
    if cnt1 < 2:
        return []
    out = []
    for mask in stoer_wagner_phase_cuts(W, 2.0 - tol):
        node_mask = mask[lab1]
        if 2 * node_mask.sum() > n:
            node_mask = ~node_mask
        out.append(node_mask)
        if len(out) >= max_cuts:
            break
    return out


def violated_blossoms(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6):
    r"""Violated blossom (2-matching comb) inequalities at ``x``, by Padberg & Hong's heuristic.

    Handles are the connected components ``H`` of the fractional edges (:math:`0 < x_e < 1`); teeth
    are the edges with :math:`x_e = 1` leaving ``H``.  With an odd number :math:`t \ge 3` of teeth
    (disjoint), the blossom :math:`x(E(H)) + \sum_i x(T_i) \le |H| + (t - 1)/2` holds for every tour;
    it is returned when ``x`` violates it.

    Returns
    -------
    list of (ndarray of bool, ndarray of int, int)
        ``(handle mask over nodes, teeth edge indices, right-hand side)`` per violated inequality.

    Examples
    --------
    >>> # two triangles {0,1,2}, {3,4,5} at x = 1/2 joined by three edges at x = 1 (Petersen-like point)
    >>> u = np.array([0, 1, 0, 3, 4, 3, 0, 1, 2])
    >>> v = np.array([1, 2, 2, 4, 5, 5, 3, 4, 5])
    >>> x = np.array([.5, .5, .5, .5, .5, .5, 1, 1, 1])
    >>> [(np.flatnonzero(h).tolist(), t.tolist(), r) for h, t, r in violated_blossoms(6, u, v, x)]
    [([0, 1, 2], [6, 7, 8], 4), ([3, 4, 5], [6, 7, 8], 4)]
    """
    x = np.asarray(x, dtype=float)
    frac = (x > tol) & (x < 1 - tol)
    if not frac.any():
        return []
    count, labels = edge_components(n, u[frac], v[frac])
    size = np.bincount(labels, minlength=count)
    touched = np.zeros(n, dtype=bool)
    touched[u[frac]] = True
    touched[v[frac]] = True
    one = np.flatnonzero(x >= 1 - tol)
    out = []
    for c in np.unique(labels[touched]):
        if size[c] < 2:
            continue
        H = labels == c
        teeth = one[H[u[one]] != H[v[one]]]
        t = teeth.size
        if t < 3 or t % 2 == 0:
            continue
        outside = np.where(H[u[teeth]], v[teeth], u[teeth])
        if np.unique(outside).size != t:
            continue
        inside = np.flatnonzero(H[u] & H[v])
        lhs = x[inside].sum() + x[teeth].sum()
        rhs = int(H.sum()) + (t - 1) // 2
        if lhs > rhs + tol:
            out.append((H, teeth, rhs))
    return out


def threshold_handles(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, thresholds: Sequence[float],
                      min_size: int = 2) -> list[np.ndarray]:
    """Node masks of the connected components (at least ``min_size`` nodes) of the edges with
    :math:`\\varepsilon < x_e < 1 - \\varepsilon`, for each threshold in turn (Grötschel & Holland's handles).

    Examples
    --------
    >>> [m.nonzero()[0].tolist() for m in threshold_handles(4, np.array([0, 2]), np.array([1, 3]),
    ...                                                      np.array([.5, 1.0]), [0.1])]
    [[0, 1]]
    """
    out = []
    for eps in thresholds:
        frac = (x > eps) & (x < 1 - eps)
        if not frac.any():
            continue
        count, labels = edge_components(n, u[frac], v[frac])
        size = np.bincount(labels, minlength=count)
        out += [labels == c for c in np.flatnonzero(size >= min_size).tolist()]
    return out


def violated_blossoms_by_threshold(n: int, u: np.ndarray, v: np.ndarray, x: np.ndarray, tol: float = 1e-6,
                                   thresholds: Sequence[float] = (1e-6, 0.1, 0.2, 0.3, 0.4)):
    r"""Violated blossom inequalities by Grötschel & Holland's threshold heuristic, with the best
    teeth of each handle.

    For each threshold :math:`\varepsilon`, the handles are the connected components ``H`` of the
    edges with :math:`\varepsilon < x_e < 1 - \varepsilon`.  For a handle, the blossom
    :math:`x(E(H)) + \sum_i x(T_i) \le |H| + (t - 1)/2` is violated iff
    :math:`\sum_i (x(T_i) - 1/2) > |H| - x(E(H)) - 1/2`, so the teeth are picked greedily among
    the edges leaving ``H`` by decreasing :math:`x_e > 1/2`, pairwise disjoint; an even count is
    made odd by dropping the weakest tooth or adding the best remaining one, whichever is better.
    Every returned inequality is valid for every tour (any odd number :math:`t \ge 3` of disjoint
    edges leaving ``H``) and violated at ``x`` by more than ``tol``; it complements
    :func:`violated_blossoms` (which takes only the :math:`x_e = 1` edges as teeth).

    Returns
    -------
    list of (ndarray of bool, ndarray of int, int)
        ``(handle mask over nodes, teeth edge indices, right-hand side)``, as :func:`violated_blossoms`.

    References
    ----------
    .. [1] Grötschel, Holland (1991), "Solution of large-scale symmetric travelling salesman
       problems", Math. Programming 51, 141–202 (the threshold heuristic for 2-matching inequalities).
    .. [2] Padberg, Rinaldi (1991), SIAM Review 33(1) (blossom separation).

    Examples
    --------
    >>> # teeth at 0.9, not 1: Padberg & Hong's heuristic sees one handle with no teeth, the
    >>> # threshold 0.1 splits it into the two triangles
    >>> edges = np.array([(0, 1), (1, 2), (0, 2), (3, 4), (4, 5), (3, 5), (0, 3), (1, 4), (2, 5)])
    >>> x = np.array([.55] * 6 + [.9] * 3)
    >>> violated_blossoms(6, edges[:, 0], edges[:, 1], x)
    []
    >>> [(np.flatnonzero(h).tolist(), t.tolist(), r)
    ...  for h, t, r in violated_blossoms_by_threshold(6, edges[:, 0], edges[:, 1], x)]
    [([0, 1, 2], [6, 7, 8], 4), ([3, 4, 5], [6, 7, 8], 4)]
    """
    x = np.asarray(x, dtype=float)
    sup = np.flatnonzero(x > tol)
    us, vs, xs = u[sup], v[sup], x[sup]
    out, seen = [], set()
    for H in threshold_handles(n, us, vs, xs, thresholds, 2):
        hsize = int(H.sum())
        key = H.tobytes()
        if key in seen:
            continue
        seen.add(key)
        hu, hv = H[us], H[vs]
        inside_x = float(xs[hu & hv].sum())
        cross = np.flatnonzero(hu != hv)
        cross = cross[np.argsort(-xs[cross], kind="stable")]
        used = set()
        teeth, rest = [], []
        for e in cross.tolist():
            a, b = int(us[e]), int(vs[e])
            if a in used or b in used:
                continue
            if xs[e] > 0.5:
                teeth.append(e)
                used.update((a, b))
            else:
                rest.append(e)
                break  # the best remaining disjoint edge: candidates come sorted by x
        if len(teeth) % 2 == 0:
            drop_gain = -(xs[teeth[-1]] - 0.5) if teeth else -np.inf
            add_gain = xs[rest[0]] - 0.5 if rest else -np.inf
            if not teeth and not rest:
                continue
            if add_gain >= drop_gain and rest:
                teeth.append(rest[0])
            else:
                teeth.pop()
        t = len(teeth)
        if t < 3:
            continue
        lhs = inside_x + float(xs[teeth].sum())
        rhs = hsize + (t - 1) // 2
        if lhs > rhs + tol:
            out.append((H, sup[np.array(teeth)], rhs))
    return out


