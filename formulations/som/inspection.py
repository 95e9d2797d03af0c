r"""A2's adaptation schema for the TSP in ``W``: segment-based winner selection with node creation
and deletion (A2 Algorithm 1, §3 and §4.4).

* **Initialisation**: the convex hull of the goals joined by shortest paths, ``m = 2n`` nodes
  placed equidistantly from a random point (shared with the modified SME, :func:`hull_ring`).
* **Winner selection** for goal ``g``: (1) a regular candidate ``ν`` by node–goal distance;
  (2) paths from ``ν`` to its two ring neighbours; (3) on each, the point closest to ``g``
  (Euclidean) and its path length to ``g``; (4) if one is shorter than ``ν``'s, a new node is
  created there and is the winner; (5) otherwise, if ``ν`` is already a winner in this epoch, a new
  node with identical weights is created and is the winner; (6) otherwise ``ν`` wins.
* **Adaptation**: along ``S(ν, g)`` by ``β|S(ν, g)|``, ``β = μ f(σ, l)``; neighbours only when
  ``β > 10⁻⁵`` (β-condition).
* **Deletion**: nodes not moved in the last ``s = 8`` epochs are removed.  We count a node as
  moved when it was a winner: with ``σ₀ = 10`` every node within the neighbourhood limit moves a
  little at every presentation, so the literal reading never deletes and the ring grew to ~20n
  nodes on ``potholes_2`` (the thesis reports ~2.3n).
* **Parameters** (§4.4): ``σ₀ = 10``, ``μ = 0.6``, ``f = 8``, neighbourhood ``δ = m/f`` (A2 prints
  ``δ = mf``; digest §13 item 4: we read ``m/f``, consistent with ``δ_max = 2n/8``), after epoch
  ``k``: ``σ ← σ(1 − 0.001k)``, ``δ ← 0.99^k · min{m/f, 2n/f}``; stop when the winner error is below
  ``ε = 0.001`` or ``σ < 10⁻⁴`` (and at 180 epochs).

Ring segments between neighbouring nodes are straight when visible and otherwise the
point–point approximate path through the nodes' cells (digest §1.3):
:math:`\min_{v_1 \in C_1, v_2 \in C_2} |p_1 v_1| + |S(v_1, v_2)| + |v_2 p_2|`.
"""

from __future__ import annotations

import numpy as np

from solvers.solving import method_options

from .ring import BestTour, Ring, adaptation_gains, hull_ring, oracle_for, order_by_winners, start_run

__all__ = ["inspection_som", "INSPECTION_PARAMETERS"]

#: A2 §4.4
INSPECTION_PARAMETERS = dict(sigma0=10.0, learning_rate=0.6, neighbouring_factor=8.0, deletion_steps=8,
                             epsilon=0.001, sigma_min=1e-4, beta_min=1e-5, max_epochs=180, nodes_per_goal=2.0)


def closest_on_polyline(poly: np.ndarray, q: np.ndarray) -> np.ndarray:
    a, b = poly[:-1], poly[1:]
    ab = b - a
    L2 = (ab ** 2).sum(axis=1)
    t = np.clip(np.where(L2 > 0, ((q - a) * ab).sum(axis=1) / np.maximum(L2, 1e-300), 0.0), 0.0, 1.0)
    pts = a + t[:, None] * ab
    return pts[np.argmin(((pts - q) ** 2).sum(axis=1))]


def segment_path(oracle, p1, c1, p2, c2, visible: bool | None = None) -> np.ndarray:
    """Point–point path between two nodes: straight when visible, else through the cells
    (``visible``: the segment test's answer when the caller has it)."""
    if oracle.map is None or (oracle.map.segment_free([p1], [p2])[0] if visible is None else visible):
        return np.array([p1, p2])
    part, pp, n = oracle.partition, oracle.point_paths, len(oracle.goals)
    V = oracle.map.vertices
    v1, v2 = part.cells[c1], part.cells[c2]
    cost = (np.linalg.norm(V[v1] - p1, axis=1)[:, None] + pp.lengths[n + v1][:, n + v2]
            + np.linalg.norm(V[v2] - p2, axis=1)[None, :])
    i, j = np.unravel_index(np.argmin(cost), cost.shape)
    mid = pp.path(n + v1[i], n + v2[j])
    return np.vstack([p1, mid, p2])


def inspection_som(problem, *, time_limit=None, seed=None, refinement: str = "pa", max_epochs: int | None = None,
                   snapshots: list | None = None, **unused):
    """Run A2's SOM schema with node creation and deletion on a :class:`~formulations.MultiGoalTour`.

    Parameters
    ----------
    problem : MultiGoalTour
    time_limit : float, optional
        Seconds, checked after every epoch.
    seed : int, optional
    refinement : {"va-0", "va-1", "pa"}
        A2 uses ``pa`` everywhere.
    max_epochs : int, optional
        Default 180.
    snapshots : list, optional
        Receives ``(epoch, node positions)`` after every epoch.

    Returns
    -------
    Result
        ``FEASIBLE`` with the best tour found.

    Examples
    --------
    >>> import formulations as F
    >>> p = F.MultiGoalTour(None, [(0, 0), (4, 0), (4, 3), (0, 3), (2, 1)])
    >>> r = inspection_som(p, seed=0)
    >>> r.status.name, round(r.objective, 4)
    ('FEASIBLE', 14.4721)

    References
    ----------
    Faigl & Přeučil 2011 (thesis paper A2), Algorithm 1, §3.3–3.4 and §4.4 (digest §3, §1.4).
    """
    bad, rng, clock = start_run(problem, "inspection SOM", unused, time_limit, seed,
                                accepted=method_options(inspection_som)[0])
    if bad is not None:
        return bad
    P = INSPECTION_PARAMETERS
    n = problem.n
    oracle = oracle_for(problem, refinement)
    ring = Ring(hull_ring(problem, max(3, int(P["nodes_per_goal"] * n)), rng), oracle)
    ids = np.arange(ring.m)
    next_id = ring.m
    last_moved = np.zeros(ring.m, dtype=np.int64)
    f = P["neighbouring_factor"]
    sigma, mu = P["sigma0"], P["learning_rate"]
    limit = ring.m / f
    best = BestTour(problem)
    stop = "epoch limit"
    epoch = 0
    for epoch in range(1, (max_epochs or P["max_epochs"]) + 1):
        inhibited = np.zeros(ring.m, dtype=bool)
        winner_id = np.full(n, -1)
        error = 0.0
        for g in rng.permutation(n):
            goal = oracle.goals[g]
            cand, dist = ring.select_winner(g)
            m = ring.m
            best_new, best_d, best_pos = None, dist, None
            for side in (-1, 1):
                nb = (cand + side) % m
                poly = segment_path(oracle, ring.nodes[cand], ring.cells[cand], ring.nodes[nb], ring.cells[nb])
                q = closest_on_polyline(poly, goal)
                cq = oracle.locate(q)[0]
                if cq < 0:
                    continue
                dq = float(oracle.node_goal_distance(q[None], np.array([cq]), g)[0])
                if dq < best_d - 1e-12:
                    best_new, best_d, best_pos = q, dq, cand + 1 if side == 1 else cand
            if best_new is not None or inhibited[cand]:
                point = best_new if best_new is not None else ring.nodes[cand].copy()
                pos = best_pos if best_new is not None else cand + 1
                ring.insert(pos, point)
                inhibited = np.insert(inhibited, pos, False)
                ids = np.insert(ids, pos, next_id)
                last_moved = np.insert(last_moved, pos, epoch)
                next_id += 1
                w, dist = pos, best_d
            else:
                w = cand
            error = max(error, dist)
            gains = adaptation_gains(ring.m, w, mu, sigma, limit, P["beta_min"])
            ring.adapt(w, g, gains)
            last_moved[w] = epoch
            inhibited[w] = True
            winner_id[g] = ids[w]
        position = {int(i): k for k, i in enumerate(ids)}
        best.offer(order_by_winners([position[int(i)] for i in winner_id]), epoch, ring.nodes)
        if snapshots is not None:
            snapshots.append((epoch, ring.nodes.copy()))
        # deletion of nodes that did not win in the last s epochs (never below n + 1 nodes)
        stale = last_moved <= epoch - P["deletion_steps"]
        if stale.any() and ring.m - stale.sum() > n:
            ring.delete(stale)
            ids, last_moved = ids[~stale], last_moved[~stale]
        sigma *= 1.0 - 0.001 * epoch
        limit = 0.99 ** epoch * min(ring.m / f, 2 * n / f)
        if error < P["epsilon"]:
            stop = f"converged (winner error {error:.2g} < epsilon)"
            break
        if sigma < P["sigma_min"]:
            stop = "sigma below sigma_min"
            break
        if clock.expired:
            stop = "time limit"
            break
    return best.result(f"A2 schema: {stop} after {epoch} epochs, best tour at epoch {best.epoch}, "
                       f"final m = {ring.m}")
