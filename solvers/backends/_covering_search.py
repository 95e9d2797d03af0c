"""The covering heuristic shared by ``"cover-local"`` (the whole method) and ``"highs-cover"`` (its
incumbents, LP-guided tours and the repair of MILP points with subtours); not a back-end itself (a
back-end never imports another back-end, so what both use lives here).

* :func:`greedy_covering_tour`: insert the node with the most uncovered groups per added length;
* :func:`improve_covering_tour`: 2-opt and Or-opt of the order (:func:`solvers.tours.local_search`),
  dropping redundant nodes, swapping a node for an outside one that covers its unique groups,
  inserting an outside node and dropping the nodes it makes redundant.

References
----------
M. Gendreau, G. Laporte, F. Semet, "The covering tour problem", Oper. Res. 45(4), 1997 (construction
and improvement); G. A. Croes (1958) (2-opt); I. Or (1976) (Or-opt).
"""

from __future__ import annotations

import numpy as np

from ..tours.local_search import local_search

__all__ = ["greedy_covering_tour", "improve_covering_tour"]


def _insertion_costs(d: np.ndarray, tour: np.ndarray, cand: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Cheapest insertion of every node of ``cand`` into the closed ``tour``: ``(cost, position)``,
    the node going after ``tour[position]``."""
    if tour.size == 0:
        return np.zeros(cand.size), np.zeros(cand.size, dtype=np.int64)
    a, b = tour, np.roll(tour, -1)
    extra = d[a[None, :], cand[:, None]] + d[cand[:, None], b[None, :]]
    if tour.size > 1:
        extra = extra - d[a, b][None, :]
    pos = np.argmin(extra, axis=1)
    return extra[np.arange(cand.size), pos], pos


def greedy_covering_tour(d: np.ndarray, M: np.ndarray, depot: int | None, rng=None, noise: float = 0.0,
                         start=None) -> list[int]:
    """A covering tour built greedily: from the depot (else a node of the smallest group), insert
    repeatedly the node with the most uncovered groups per added length at its cheapest position.
    With ``rng`` the start node is drawn at random and each score is scaled by a random factor in
    ``[1 - noise, 1 + noise]`` (the restarts of ``"cover-local"``).  ``start``: nodes inserted first
    (each at its cheapest position; the LP-guided tours of ``"highs-cover"``).

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(5.0), np.arange(5.0)))
    >>> M = np.zeros((5, 2), bool); M[[1, 4], 0] = True; M[3, 1] = True
    >>> greedy_covering_tour(d, M, depot=0)
    [0, 3, 1]
    """
    n, m = M.shape
    if start is not None and len(start):
        tour = [int(depot)] if depot is not None else []
        for v in start:
            v = int(v)
            if v not in tour:
                if len(tour) < 2:
                    tour.append(v)
                else:
                    _, pos = _insertion_costs(d, np.asarray(tour), np.array([v]))
                    tour.insert(int(pos[0]) + 1, v)
    elif depot is not None:
        tour = [int(depot)]
    elif m:
        smallest = np.flatnonzero(M[:, int(np.argmin(M.sum(axis=0)))])
        if rng is None:
            tour = [int(smallest[np.argmax(M[smallest].sum(axis=1))])]
        else:
            tour = [int(rng.choice(smallest))]
    else:
        return [0]
    counts = M[tour].sum(axis=0)
    tiny = 1e-12 * max(1.0, float(d.max(initial=0.0)))
    in_tour = np.zeros(n, dtype=bool)
    in_tour[tour] = True
    while (counts == 0).any():
        gain = M[:, counts == 0].sum(axis=1)
        cand = np.flatnonzero((gain > 0) & ~in_tour)
        cost, pos = _insertion_costs(d, np.asarray(tour), cand)
        score = gain[cand] / np.maximum(cost, tiny)
        if rng is not None and noise:
            score = score * rng.uniform(1 - noise, 1 + noise, cand.size)
        k = int(np.argmax(score))
        v = int(cand[k])
        tour.insert(int(pos[k]) + 1, v)
        in_tour[v] = True
        counts = counts + M[v]
    return tour


def _drop_redundant(d, M, depot, tour: list[int], tol: float) -> tuple[list[int], bool]:
    """Remove, one at a time, the node whose groups are all covered twice and whose removal shortens
    the tour most (or keeps its length)."""
    changed = False
    while len(tour) > 1:
        t = np.asarray(tour)
        counts = M[t].sum(axis=0)
        ok = ~((M[t] & (counts == 1)[None, :]).any(axis=1))
        if depot is not None:
            ok &= t != depot
        if not ok.any():
            break
        p, q = np.roll(t, 1), np.roll(t, -1)
        gain = d[p, t] + d[t, q] - (d[p, q] if t.size > 2 else 0.0)
        gain = np.where(ok, gain, -np.inf)
        k = int(np.argmax(gain))
        if gain[k] < -tol:
            break
        del tour[k]
        changed = True
    return tour, changed


def _swap_nodes(d, M, depot, tour: list[int], tol: float, deadline=None) -> tuple[list[int], bool]:
    """One sweep of node swaps: replace a tour node by an outside node that covers the groups only it
    covers, at the cheapest position, when the tour gets shorter (first improvement per node)."""
    import time

    n = d.shape[0]
    changed = False
    k = 0
    while k < len(tour) and len(tour) > 1:
        if deadline is not None and time.perf_counter() > deadline:
            break
        v = tour[k]
        if v == depot:
            k += 1
            continue
        t = np.asarray(tour)
        counts = M[t].sum(axis=0)
        uniq = M[v] & (counts == 1)
        in_tour = np.zeros(n, dtype=bool)
        in_tour[t] = True
        cand = np.flatnonzero(~in_tour & M[:, uniq].all(axis=1))
        if cand.size:
            p, q = t[k - 1], t[(k + 1) % t.size]
            removal = d[p, v] + d[v, q] - (d[p, q] if t.size > 2 else 0.0)
            rest = np.delete(t, k)
            cost, pos = _insertion_costs(d, rest, cand)
            j = int(np.argmin(cost))
            if cost[j] < removal - tol:
                rest = rest.tolist()
                rest.insert(int(pos[j]) + 1, int(cand[j]))
                tour = rest
                changed = True
        k += 1
    return tour, changed


def _insert_and_drop(d, M, depot, tour: list[int], tol: float, tries: int = 40, deadline=None
                     ) -> tuple[list[int], bool]:
    """Insert an outside node that covers some group (cheapest insertions first, at most ``tries``)
    and drop the nodes that become redundant; keep the first result that is shorter."""
    import time

    n = d.shape[0]
    t = np.asarray(tour)
    if t.size < 2:
        return tour, False
    in_tour = np.zeros(n, dtype=bool)
    in_tour[t] = True
    cand = np.flatnonzero(~in_tour & M.any(axis=1))
    if not cand.size:
        return tour, False
    cost, pos = _insertion_costs(d, t, cand)
    now = float(d[t, np.roll(t, -1)].sum())
    for k in np.argsort(cost, kind="stable")[:tries]:
        if deadline is not None and time.perf_counter() > deadline:
            break
        trial = list(tour)
        trial.insert(int(pos[k]) + 1, int(cand[k]))
        trial, _ = _drop_redundant(d, M, depot, trial, tol)
        tt = np.asarray(trial)
        if float(d[tt, np.roll(tt, -1)].sum()) < now - tol if tt.size > 1 else now > tol:
            return trial, True
    return tour, False


def improve_covering_tour(d: np.ndarray, M: np.ndarray, depot: int | None, tour, deadline=None) -> list[int]:
    """Local search on a covering tour until no move shortens it: 2-opt and Or-opt of the order
    (:func:`solvers.tours.local_search`), dropping redundant nodes, swapping a node for an outside
    one that covers its unique groups, inserting an outside node and dropping what it makes redundant.  The result is never longer than ``tour`` and covers the same
    groups.

    Examples
    --------
    >>> d = np.abs(np.subtract.outer(np.arange(5.0), np.arange(5.0)))
    >>> M = np.zeros((5, 1), bool); M[[2, 4], 0] = True
    >>> improve_covering_tour(d, M, 0, [0, 4, 3, 2])
    [0, 2]
    """
    import time

    tour = [int(v) for v in tour]
    tol = 1e-9 * max(1.0, float(d.max(initial=0.0)))

    def length(t):
        return float(d[t, np.roll(t, -1)].sum()) if len(t) > 1 else 0.0

    best = length(tour)
    while True:
        if len(tour) >= 4:
            sub = d[np.ix_(tour, tour)]
            order = local_search(sub, list(range(len(tour))), True, deadline)
            cand = [tour[i] for i in order]
            if length(cand) < best - tol:
                tour = cand
        tour, _ = _drop_redundant(d, M, depot, tour, tol)
        if deadline is None or time.perf_counter() < deadline:
            tour, _ = _swap_nodes(d, M, depot, tour, tol, deadline)
        tour, _ = _drop_redundant(d, M, depot, tour, tol)
        if deadline is None or time.perf_counter() < deadline:
            tour, _ = _insert_and_drop(d, M, depot, tour, tol, deadline=deadline)
        now = length(tour)
        if now >= best - tol or (deadline is not None and time.perf_counter() > deadline):
            return tour
        best = now
