r"""Somhom's SME self-organising map for the TSP in ``W``, original and modified (A1).

Each epoch presents the goals in a random order; every goal selects a winner among the nodes not
yet inhibited in this epoch, the winner and its ring neighbours move towards the goal along the
path :math:`S(\nu, g)` by :math:`\mu f(\sigma, d)|S(\nu, g)|`, and the winner is inhibited.  The
tour is read from the winners' order along the ring; the best tour of any epoch is kept.

**Original** (A1 §4.1, Table 9 "Original SME"; digest §1.2): ring of ``m = 2n`` nodes on a 5 mm
circle around the first goal, ``μ = 0.6``, ``α = 0.1`` (``σ ← (1 − α)σ`` per epoch),
``σ₀ = 12.41 n + 0.06``, ``f = 0`` for ``d ≥ 0.2 m``, ``δ = 0.001`` (stop when every winner is within
δ of its goal), at most 180 epochs; ``pa`` refinement, exact (``geodesic``) winner.

**Modified** (A1 Table 9 "Modified SME"; Table 10 uses ``pa``): ``hull`` initialisation,
``informed`` winner selection, β-condition (neighbours with ``μf < 10⁻⁵`` do not move) and the
Zhang–Bai–Hu rules: learning rate ``μ = 1/∛k`` in epoch ``k``, ``σ₀ = 10``, gain
``σ ← σ(1 − 0.01k)`` and neighbourhood limit ``d = 0.4 m`` shrunk ``d ← 0.98 d`` after every epoch.

Misprint (digest §13 item 3): A1 gives ``μ = 1/∛k``, A2 and A3 print ``1/∜k``.  We follow A1 (the
paper whose Table 10 we compare with); ``learning_rate_root=4`` gives the other reading.

Where the number of nodes is concerned A1 quotes ``2.5 n`` from the literature while A2, A4 and the
commentary use ``2n``; we use ``2n`` (option ``nodes_per_goal``).
"""

from __future__ import annotations

import numpy as np

from solvers.solving import method_options

from .ring import BestTour, Ring, RingGains, oracle_for, order_by_winners, start_run
from .switches import (FULL_SEARCH_EVERY, INITIALISATIONS, MSNF_BETA, MSNF_GAMMA, WINNER_MODES, approximate_move,
                       candidate_mask, check_switch, initial_nodes)

__all__ = ["sme"]

#: A1 Table 9 / digest §1.2 parameters of the SME
SME_PARAMETERS = dict(learning_rate=0.6, alpha=0.1, delta=0.001, max_epochs=180, nodes_per_goal=2.0,
                      init_radius=0.005, neighbourhood_fraction=0.2)
#: Zhang–Bai–Hu rules of the modified SME (A1 §4.4)
ZBH_PARAMETERS = dict(sigma0=10.0, neighbourhood_fraction=0.4, neighbourhood_decay=0.98, gain_rate=0.01,
                      beta_min=1e-5)
#: the parameter rules of A1 Table 5 (plus Vieira et al.'s, A1 §4.4)
RULES = ("original", "decreasing-d", "zhang-bai-hu", "vieira")


def sme(problem, *, variant: str = "modified", time_limit=None, seed=None, refinement: str = "pa",
        learning_rate_root: int = 3, nodes_per_goal: float | None = None, max_epochs: int | None = None,
        snapshots: list | None = None, winner: str | None = None, beta: bool | None = None,
        adaptation: str = "path", rules: str | None = None, init: str | None = None, msnf: bool = False,
        candidates: int | None = None, **unused):
    r"""Run the SME self-organising map on a :class:`~formulations.MultiGoalTour`.

    The switches ``winner`` … ``candidates`` are A1's ablations (Tables 3–6); each defaults to the
    choice of the ``variant``, so the two variants are Table 9's.

    Parameters
    ----------
    problem : MultiGoalTour
    variant : {"original", "modified"}
        See the module docstring (A1 Table 9).
    time_limit : float, optional
        Seconds; checked after every epoch (the best tour so far is returned).
    seed : int, optional
        Seeds the goal presentation order, the hull starting point and the MSNF draws.
    refinement : {"va-0", "va-1", "pa"}
        Node–goal path refinement (A1 §4.3, Table 6); Table 10 uses ``pa``.
    learning_rate_root : {3, 4}
        ``μ = k^{-1/3}`` (A1) or ``k^{-1/4}`` (A2/A3) under the Zhang–Bai–Hu and Vieira rules.
    nodes_per_goal : float, optional
        Ring size ``m = nodes_per_goal · n`` (default 2).
    max_epochs : int, optional
        Default 180.
    snapshots : list, optional
        When given, ``(epoch, node positions)`` pairs are appended after every epoch.
    winner : {"geodesic", "euclid-pre", "informed"}, optional
        Winner selection (A1 Table 3, :mod:`formulations.som.switches`); default ``"euclid-pre"``
        (original: the same winners as ``"geodesic"``, fewer path queries) or ``"informed"`` (modified).
    beta : bool, optional
        The β-condition (neighbours with ``μf < 10⁻⁵`` stay; A1 Table 4); default: modified only.
    adaptation : {"path", "approx"}
        Neighbours move along their own paths (default) or by A1's approximate adaptation (Table 4).
    rules : {"original", "decreasing-d", "zhang-bai-hu", "vieira"}, optional
        Parameter rules (A1 Table 5): the original SME's (``μ = 0.6``, ``σ ← (1−α)σ``,
        ``σ₀ = 12.41n + 0.06``, ``d = 0.2m``), the same with ``d ← 0.98d`` per epoch, Zhang–Bai–Hu's
        (module docstring) or Vieira et al.'s (``μ = 1/∛k``, ``σ ← σ(1 − 0.01k)``, ``σ₀ = m/32``,
        ``d = 0.2m``).  Default: ``"original"`` or ``"zhang-bai-hu"`` by variant.
    init : {"first", "center", "dev", "hull", "frame"}, optional
        Initialisation (A1 §4.4); default ``"first"`` (original), ``"hull"`` (modified).
    msnf : bool
        Murakoshi–Sato's multiple-scale neighbourhood functions on the SME (not in Table 9).
    candidates : int, optional
        A1's ``C*``: the winner search looks at the ``C*`` ring nodes around the goal's previous
        winner, with a full search every 10 epochs (A1 uses ``C* = 250`` in the co-adaptive net).

    Returns
    -------
    Result
        ``FEASIBLE`` with the best tour found (a :class:`~formulations.MultiGoalTourSolution`);
        ``raw`` holds ``epochs``, ``best_epoch``, ``last_length`` (the tour of the last epoch) and
        ``error`` (the final largest winner–goal distance).

    Examples
    --------
    >>> import formulations as F
    >>> p = F.MultiGoalTour(None, [(0, 0), (4, 0), (4, 3), (0, 3), (2, 1)])
    >>> r = sme(p, variant="original", seed=1)
    >>> r.status.name, round(r.objective, 4)
    ('FEASIBLE', 14.4721)
    >>> round(sme(p, rules="vieira", init="frame", msnf=True, seed=1).objective, 4) >= 14.4721 - 1e-9
    True

    References
    ----------
    Faigl 2013, A1 §4.1 and §4.4, Tables 3–6 and 9–11 (digest §1.2, §2).
    """
    if learning_rate_root not in (3, 4):
        raise ValueError(f"learning_rate_root must be 3 (A1) or 4 (A2/A3), got {learning_rate_root!r}")
    bad, rng, clock = start_run(problem, "SME", unused, time_limit, seed, variant=variant,
                                accepted=method_options(sme)[0])
    if bad is not None:
        return bad
    modified = variant == "modified"
    winner = winner or ("informed" if modified else "euclid-pre")
    rules = rules or ("zhang-bai-hu" if modified else "original")
    init = init or ("hull" if modified else "frame" if rules == "vieira" else "first")
    beta = modified if beta is None else bool(beta)
    check_switch("winner", winner, WINNER_MODES)
    check_switch("rules", rules, RULES)
    check_switch("init", init, INITIALISATIONS)
    check_switch("adaptation", adaptation, ("path", "approx"))
    if candidates is not None and (isinstance(candidates, bool) or not isinstance(candidates, (int, np.integer))
                                   or candidates < 1):
        raise ValueError(f"candidates must be a positive integer (A1's C*), got {candidates!r}")
    P, Z = SME_PARAMETERS, ZBH_PARAMETERS
    n = problem.n
    m = max(3, int(round((nodes_per_goal or P["nodes_per_goal"]) * n)))
    epochs = max_epochs or P["max_epochs"]
    oracle = oracle_for(problem, refinement)
    ring = Ring(initial_nodes(problem, init, m, rng, P["init_radius"]), oracle)
    if rules == "zhang-bai-hu":
        sigma, limit = Z["sigma0"], Z["neighbourhood_fraction"] * m
    elif rules == "vieira":
        sigma, limit = m / 32.0, P["neighbourhood_fraction"] * m
    else:
        sigma, limit = 12.41 * n + 0.06, P["neighbourhood_fraction"] * m
    beta_min = Z["beta_min"] if beta else 0.0
    best = BestTour(problem)
    previous = np.full(n, -1)
    stop = "epoch limit"
    epoch, length, error = 0, np.inf, np.inf

    def step(g, error):
        """Goal ``g``'s winner search and adaptation (the epoch's state is read from the enclosing scope)."""
        nonlocal gains
        excluded = inhibited
        window = candidate_mask(m, previous[g], candidates, epoch)
        if window is not None and not (window | inhibited).all():
            excluded = window | inhibited
        w, dist = ring.select_winner(g, excluded=excluded, initial=previous[g] if winner == "informed" else None,
                                     exhaustive=winner == "geodesic")
        error = max(error, dist)
        if msnf:
            gains = scales[rng.integers(6)]
        idx, frac = gains.at(w)
        if adaptation == "approx":
            approximate_move(ring, w, idx, g, frac)
        else:
            ring.move(idx, g, frac)
        inhibited[w] = True
        winner_of[g] = w
        return error

    for epoch in range(1, epochs + 1):
        mu = epoch ** (-1.0 / learning_rate_root) if rules in ("zhang-bai-hu", "vieira") else P["learning_rate"]
        inhibited = np.zeros(m, dtype=bool)
        winner_of = np.full(n, -1)
        error = 0.0
        # beta-condition (modified); movements below 1e-12 of the path change nothing in floats
        if msnf:
            scales = [RingGains(m, b * mu, sigma * np.sqrt(c), limit, max(beta_min, 1e-12))
                      for b, c in zip(MSNF_BETA, MSNF_GAMMA)]
        else:
            gains = RingGains(m, mu, sigma, limit, max(beta_min, 1e-12))
        order = rng.permutation(n)
        if ring.kernels is not None and not msnf and adaptation == "path":
            error = ring.kernels.sme_epoch(ring, order, previous, winner_of, inhibited, gains, winner == "informed",
                                           winner == "geodesic", candidates, epoch % FULL_SEARCH_EVERY == 0, step,
                                           error)
        else:
            for g in order:
                error = step(g, error)
        previous = winner_of
        length = best.offer(order_by_winners(winner_of), epoch, ring.nodes)
        if snapshots is not None:
            snapshots.append((epoch, ring.nodes.copy()))
        if rules in ("zhang-bai-hu", "vieira"):
            sigma *= max(0.0, 1.0 - Z["gain_rate"] * epoch)
        else:
            sigma *= 1.0 - P["alpha"]
        if rules in ("zhang-bai-hu", "decreasing-d"):
            limit *= Z["neighbourhood_decay"]
        if error <= P["delta"]:
            stop = f"converged (winner error {error:.2g} <= delta)"
            break
        if clock.expired:
            stop = "time limit"
            break
    return best.result(f"SME {variant}: {stop} after {epoch} epochs, best tour at epoch {best.epoch}, m = {m}",
                       raw={"epochs": epoch, "best_epoch": best.epoch, "last_length": length, "error": error})
