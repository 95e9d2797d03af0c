"""The §6 flow network of landmark selection (k vertex-disjoint paths through the window graph, tracking
cost on every primitive interval passed) and its LP."""

from __future__ import annotations

from typing import Callable

import numpy as np

from solvers import FlowNetwork

from .solution import LandmarkSchedule


def flow_network(problem, switch_arcs: str | None = None) -> tuple[FlowNetwork, Callable]:
    """The min-cost flow network of §6 / Fig. 5 and its decoder.

    Nodes ``v_{e,t}`` for every window ``e = [x_i, x_j]`` and ``i <= t <= j`` (the *interval
    sub-path*, arcs ``v_{e,t} → v_{e,t+1}`` of capacity 1 and cost ``c_{l(e)} u_t``), a source
    ``S`` with one arc of capacity ``k`` to ``x_0``, arcs ``x_0 → v_{e,0}`` (capacity 1, cost
    ``d_{l(e)}``) for windows starting at the origin, arcs ``v_{e,P} → x_{m+1}`` (capacity 1,
    cost 0) for windows ending at the goal and ``x_{m+1} → T`` of capacity ``k``; ``k`` units flow
    from ``S`` to ``T``.  A switch from window ``e`` to ``f`` at endpoint ``t`` costs
    ``d_{l(f)}``:

    * ``switch_arcs="pairwise"``: an arc ``v_{e,t} → v_{f,t}`` for every such pair, as drawn in
      Fig. 5 (omitting, when ``switch_back=False``, those with ``start(f) < start(e)``);
    * ``switch_arcs="hub"`` (the default with ``switch_back=True``): arcs ``v_{e,t} → h_t``
      (cost 0) and ``h_t → v_{f,t}`` (cost ``d_{l(f)}``) through one hub per endpoint — the same
      switches at the same costs with O(windows × endpoints) instead of O(pairs) arcs.  As in
      §4, middle-to-middle switches are left out without loss of optimality (tracking costs are
      linear along the path, so such a switch can slide, at no extra cost, to where ``e`` ends or
      ``f`` starts): ``e`` leaves at ``t`` only when it ends there or some window starts there,
      ``f`` enters only when it starts there or some window ends there.  The equality of the two
      networks' optima is tested on random instances.

    Only useful switches get arcs: ``e`` was tracked before ``t`` and ``f`` is tracked after it.

    Returns
    -------
    (FlowNetwork, decode)
        ``decode(flow)`` is the :class:`LandmarkSchedule` of an integral flow.
    """
    if switch_arcs is None:
        switch_arcs = "hub" if problem.switch_back else "pairwise"
    if switch_arcs not in ("hub", "pairwise"):
        raise ValueError(f"switch_arcs must be 'hub' or 'pairwise', got {switch_arcs!r}")
    if switch_arcs == "hub" and not problem.switch_back:
        raise ValueError("switch_arcs='hub' allows every switch: it needs switch_back=True")
    P, k = problem.num_intervals, problem.k
    lo, hi = problem._span
    m = problem.windows.m
    lm = problem._landmark_index
    nodes_per = hi - lo + 1
    offset = np.concatenate([[0], np.cumsum(nodes_per)])
    n_sub = int(offset[-1])
    S, X0, X1, T = n_sub, n_sub + 1, n_sub + 2, n_sub + 3
    # tracking arcs v_{e,t} -> v_{e,t+1}
    count = hi - lo
    win = np.repeat(np.arange(m), count)
    step = np.arange(win.size) - np.repeat(np.cumsum(count) - count, count)
    t_of = lo[win] + step
    tr_tail = offset[win] + step
    tr_cost = problem.tracking_cost[lm[win]] * problem.interval_unit[t_of]
    # switch arcs at interior endpoints t = 1..P-1
    t_all = np.repeat(lo, nodes_per) + (np.arange(n_sub) - np.repeat(offset[:-1], nodes_per))
    w_all = np.repeat(np.arange(m), nodes_per)
    inner = (t_all > 0) & (t_all < P)
    leave = inner & (t_all > lo[w_all])          # window tracked before t
    enter = inner & (t_all < hi[w_all])          # window tracked after t
    extra_tail, extra_head, extra_cost = [], [], []
    n_nodes = n_sub + 4
    if switch_arcs == "hub":
        starts_at = np.zeros(P + 1, dtype=bool)
        starts_at[lo] = True
        ends_at = np.zeros(P + 1, dtype=bool)
        ends_at[hi] = True
        leave &= (t_all == hi[w_all]) | starts_at[t_all]      # type 1 (e ends) or type 2 (some start)
        enter &= (t_all == lo[w_all]) | ends_at[t_all]        # type 2 (f starts) or type 1 (some end)
        hub = n_nodes + t_all - 1                # hub of endpoint t
        n_nodes += max(P - 1, 0)
        a = np.flatnonzero(leave)
        extra_tail.append(a), extra_head.append(hub[a]), extra_cost.append(np.zeros(a.size))
        b = np.flatnonzero(enter)
        extra_tail.append(hub[b]), extra_head.append(b), extra_cost.append(problem.detection_cost[lm[w_all[b]]])
    else:
        src = np.flatnonzero(leave)
        dst = np.flatnonzero(enter)
        src = src[np.argsort(t_all[src], kind="stable")]
        dst = dst[np.argsort(t_all[dst], kind="stable")]
        ts, td = t_all[src], t_all[dst]
        # every (src, dst) pair at the same endpoint: repeat each src over the dst group of its t
        d_lo = np.searchsorted(td, ts, side="left")
        d_hi = np.searchsorted(td, ts, side="right")
        reps = d_hi - d_lo
        tails = np.repeat(src, reps)
        heads = dst[np.repeat(d_lo, reps) + (np.arange(reps.sum()) - np.repeat(np.cumsum(reps) - reps, reps))]
        we, wf = w_all[tails], w_all[heads]
        ok = we != wf
        if not problem.switch_back:
            ok &= problem.windows.start[wf] >= problem.windows.start[we]
        tails, heads = tails[ok], heads[ok]
        extra_tail.append(tails), extra_head.append(heads)
        extra_cost.append(problem.detection_cost[lm[w_all[heads]]])
    first = np.flatnonzero(lo == 0)
    last = np.flatnonzero(hi == P)
    tail = np.concatenate([tr_tail, *extra_tail, [S], np.full(first.size, X0), offset[last] + (hi - lo)[last], [X1]])
    head = np.concatenate([tr_tail + 1, *extra_head, [X0], offset[first], np.full(last.size, X1), [T]])
    n_tr = tr_tail.size
    n_sw = sum(x.size for x in extra_tail)
    cap = np.ones(tail.size)
    cap[n_tr + n_sw] = cap[-1] = k
    if switch_arcs == "hub":
        cap[n_tr:n_tr + n_sw] = 1.0
    cost = np.concatenate([tr_cost, *extra_cost, [0.0], problem.detection_cost[lm[first]], np.zeros(last.size), [0.0]])
    supply = np.zeros(n_nodes)
    supply[S], supply[T] = k, -k
    net = FlowNetwork(n_nodes, tail, head, cap, cost, supply)
    land_of_arc = lm[win]

    def decode(flow):
        f = np.asarray(flow, dtype=float)[:n_tr]
        used = np.flatnonzero(f > 0.5)
        order = np.lexsort((land_of_arc[used], t_of[used]))
        rows, lms = t_of[used][order], land_of_arc[used][order]
        tracked = np.full((P, k), -1, dtype=np.int64)
        counts = np.bincount(rows, minlength=P)
        if np.all(counts == k):
            tracked = lms.reshape(P, k)
        else:  # not k per interval: leave what fits, verify() reports it
            for r in range(P):
                sel = lms[rows == r][:k]
                tracked[r, :sel.size] = sel
        return problem.make_schedule(tracked) if (tracked >= 0).all() else LandmarkSchedule(
            problem.endpoints, tracked, problem.landmarks)

    return net, decode
