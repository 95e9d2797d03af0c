"""Inter-route local search for several routes on one distance matrix: relocate / or-opt segments,
exchange, 2-opt* tails, intra-route 2-opt / Or-opt, and an iterated local search with ruin-and-recreate.
"""

from __future__ import annotations

import numpy as np

from .local_search import or_opt, two_opt

__all__ = ["RouteSearch"]


class RouteSearch:
    """Inter-route local search and iterated local search on several routes over one distance matrix
    (the machinery of :class:`formulations.MultiRobotAssignment`'s ``"local-search"`` method).

    Parameters
    ----------
    distances : array_like, shape (N, N)
        Distances between nodes (``inf`` where no path exists).
    starts : sequence of int
        The start node of each route.
    closed : bool
        Routes return to their start; otherwise they end anywhere (a sentinel end node).
    minmax : bool
        Minimise the longest route (else the sum).
    tol_scale : float
        Scale of route lengths for the acceptance tolerance.

    Every route is held as a node sequence ``[start, g_1, ..., g_k, end]`` over an extended distance
    matrix: ``end`` is the start for closed routes and a sentinel node at distance 0 from every node
    for open routes, so one formula prices moves of both kinds.  Missing paths (``inf``) get a large
    finite penalty; the caller's model judges the final routes.

    Neighbourhoods between two routes ``A`` and ``B`` (all candidates of a pair priced at once with
    numpy): *relocate / or-opt* (a segment of 1–3 goals of ``A``, either direction, to its best
    position in ``B``), *exchange* (one goal of ``A`` against one of ``B``, each at its best position
    in the other route) and *2-opt\\** (swap the tails of ``A`` and ``B``).  A changed route is then
    improved by 2-opt and Or-opt.  Min-max accepts a move when the pair's (longer route, sum)
    decreases lexicographically — the longest route never grows and plateaus of equal maxima are
    crossed by shortening the sum; min-sum accepts a shorter pair.
    """

    def __init__(self, distances, starts, closed: bool, minmax: bool, tol_scale: float):
        D = np.array(distances, dtype=float)
        fin = np.isfinite(D)
        big = 10.0 * (float(D[fin].sum()) + 1.0)
        N = D.shape[0]
        X = np.zeros((N + 1, N + 1))
        X[:N, :N] = np.where(fin, D, big)
        self.D = X
        self.sentinel = N
        self.starts = [int(v) for v in starts]
        self.m = len(self.starts)
        self.ends = list(self.starts) if closed else [N] * self.m
        self.minmax = bool(minmax)
        self.tol = 1e-9 * max(1.0, tol_scale)
        self.big = big

    # ---------------------------------------------------------------- basics
    def seq(self, r, route):
        return np.asarray([self.starts[r], *route, self.ends[r]], dtype=np.int64)

    def length(self, r, route) -> float:
        s = self.seq(r, route)
        return float(self.D[s[:-1], s[1:]].sum())

    def key(self, lengths):
        return (float(lengths.max()), float(lengths.sum())) if self.minmax else (float(lengths.sum()), 0.0)

    def better(self, a, b) -> bool:
        """Key ``a`` strictly better than ``b`` (lexicographic with tolerance)."""
        return a[0] < b[0] - self.tol or (a[0] <= b[0] + self.tol and a[1] < b[1] - self.tol)

    def _pick(self, nA, nB, la, lb):
        """The best candidate by the pair rule, or None: flat index into ``nA``/``nB``."""
        if self.minmax:
            prim, sec = np.maximum(nA, nB), nA + nB
            cp, cs = max(la, lb), la + lb
            ok = (prim < cp - self.tol) | ((prim <= cp + self.tol) & (sec < cs - self.tol))
        else:
            prim = sec = nA + nB
            cp = cs = la + lb
            ok = prim < cp - self.tol
        if not ok.any():
            return None
        idx = np.flatnonzero(ok.ravel())
        p, s = prim.ravel()[idx], sec.ravel()[idx]
        return int(idx[np.lexsort((s, p))[0]])

    def insertion(self, r, route, nodes):
        """Best insertion position and cost of each node of ``nodes`` into ``route``."""
        D = self.D
        s = self.seq(r, route)
        a, b = s[:-1], s[1:]
        nodes = np.asarray(nodes, dtype=np.int64)
        cost = D[a[None, :], nodes[:, None]] + D[nodes[:, None], b[None, :]] - D[a, b][None, :]
        pos = np.argmin(cost, axis=1)
        return pos, cost[np.arange(nodes.size), pos]

    # ---------------------------------------------------------------- intra-route
    def polish(self, r, route, oropt: bool = False):
        """2-opt (then Or-opt) of one route (kept only if shorter)."""
        if len(route) < 3:
            return list(route)
        s, e = self.starts[r], self.ends[r]
        nodes = [s, *route] + ([e] if e == self.sentinel else [])
        d = self.D[np.ix_(nodes, nodes)].copy()
        if e == self.sentinel:  # the sentinel comes after the goals and before the start
            k = len(nodes) - 1
            d[k, 1:k] = self.big
            d[0, k] = self.big
            d[k, 0] = 0.0
        order = list(range(len(nodes)))
        best = float(d[order, np.roll(order, -1)].sum())
        while True:
            order = two_opt(d, order)
            if oropt:
                order = or_opt(d, order)
            c = float(d[order, np.roll(order, -1)].sum())
            if c >= best - 1e-12 or not oropt:
                break
            best = c
        i = order.index(0)
        order = order[i:] + order[:i]
        new = [nodes[v] for v in order[1:] if v < len(route) + 1]
        return new if self.length(r, new) < self.length(r, route) - 1e-12 else list(route)

    # ---------------------------------------------------------------- inter-route moves
    def relocate(self, A, B, routes, lengths):
        """Best segment (1–3 goals, either direction) of route A moved into route B."""
        D = self.D
        rA = routes[A]
        kA = len(rA)
        if kA == 0:
            return None
        sA, sB = self.seq(A, rA), self.seq(B, routes[B])
        a, b = sB[:-1], sB[1:]
        ab = D[a, b]
        best = None
        for L in (1, 2, 3):
            if L > kA:
                break
            i = np.arange(1, kA - L + 2)                       # segment sA[i .. i+L-1]
            first, last = sA[i], sA[i + L - 1]
            prev, nxt = sA[i - 1], sA[i + L]
            seg = np.stack([sA[i + t] for t in range(L)], axis=1)
            inner_f = D[seg[:, :-1], seg[:, 1:]].sum(axis=1) if L > 1 else np.zeros(i.size)
            inner_b = D[seg[:, 1:], seg[:, :-1]].sum(axis=1) if L > 1 else np.zeros(i.size)
            newA = lengths[A] - (D[prev, first] + inner_f + D[last, nxt] - D[prev, nxt])
            ins_f = D[a[None, :], first[:, None]] + inner_f[:, None] + D[last[:, None], b[None, :]] - ab
            ins_b = D[a[None, :], last[:, None]] + inner_b[:, None] + D[first[:, None], b[None, :]] - ab
            rev = ins_b < ins_f
            ins = np.where(rev, ins_b, ins_f)
            nA = np.broadcast_to(newA[:, None], ins.shape)
            nB = lengths[B] + ins
            k = self._pick(nA, nB, lengths[A], lengths[B])
            if k is None:
                continue
            si, e = divmod(k, ins.shape[1])
            cand = (float(max(nA.flat[k], nB.flat[k])), float(nA.flat[k] + nB.flat[k]))
            if best is None or cand < best[0]:
                piece = [int(v) for v in seg[si]]
                if rev[si, e]:
                    piece = piece[::-1]
                start = int(i[si]) - 1
                newA_route = rA[:start] + rA[start + L:]
                newB_route = routes[B][:e] + piece + routes[B][e:]
                best = (cand, newA_route, newB_route)
        return None if best is None else (best[1], best[2])

    def exchange(self, A, B, routes, lengths):
        """Best swap of one goal of A with one goal of B, each at its best position in the other route."""
        D = self.D
        rA, rB = routes[A], routes[B]
        if not rA or not rB:
            return None
        sA, sB = self.seq(A, rA), self.seq(B, rB)

        def after_swap(s, length, incoming):
            k = s.size - 2
            g = s[1:k + 1]
            p, q = s[:k], s[2:k + 2]
            rem = D[p, g] + D[g, q] - D[p, q]                                        # (k,)
            a, b = s[:-1], s[1:]
            ins = D[a[None, :], incoming[:, None]] + D[incoming[:, None], b[None, :]] - D[a, b][None, :]
            edges = np.arange(k + 1)
            adj = (edges[None, :] == np.arange(k)[:, None]) | (edges[None, :] == np.arange(1, k + 1)[:, None])
            masked = np.where(adj[:, None, :], np.inf, ins[None, :, :]).min(axis=2)     # (k, len incoming)
            repl = D[p[:, None], incoming[None, :]] + D[incoming[None, :], q[:, None]] - D[p, q][:, None]
            return length - rem[:, None] + np.minimum(masked, repl)                  # (k, len incoming)

        nA = after_swap(sA, lengths[A], sB[1:-1])            # (kA, kB): A without g_i, with h_j
        nB = after_swap(sB, lengths[B], sA[1:-1]).T          # (kA, kB)
        k = self._pick(nA, nB, lengths[A], lengths[B])
        if k is None:
            return None
        i, j = divmod(k, len(rB))
        g, h = rA[i], rB[j]
        a_wo = rA[:i] + rA[i + 1:]
        b_wo = rB[:j] + rB[j + 1:]
        pa, _ = self.insertion(A, a_wo, [h])
        pb, _ = self.insertion(B, b_wo, [g])
        return a_wo[:int(pa[0])] + [h] + a_wo[int(pa[0]):], b_wo[:int(pb[0])] + [g] + b_wo[int(pb[0]):]

    def two_opt_star(self, A, B, routes, lengths):
        """Best exchange of the tails of A and B (cut after position i of A and j of B)."""
        D = self.D
        rA, rB = routes[A], routes[B]
        sA, sB = self.seq(A, rA), self.seq(B, rB)
        kA, kB = len(rA), len(rB)
        pA = np.concatenate([[0.0], np.cumsum(D[sA[:-1], sA[1:]])])
        pB = np.concatenate([[0.0], np.cumsum(D[sB[:-1], sB[1:]])])

        def joined(sX, pX, sY, pY, kY, endX):
            # head sX[0..i] + tail sY[j+1..kY] + endX, for i in 0..kX, j in 0..kY
            i = np.arange(sX.size - 1)
            j = np.arange(kY + 1)
            head = pX[i][:, None]
            t0 = np.minimum(j + 1, kY)            # first goal of the tail (when non-empty)
            tail = D[sX[i][:, None], sY[t0][None, :]] + (pY[kY] - pY[t0])[None, :] + D[sY[kY], endX]
            empty = D[sX[i], endX][:, None]
            return head + np.where((j < kY)[None, :], tail, empty)

        nA = joined(sA, pA, sB, pB, kB, self.ends[A])                 # (kA+1, kB+1)
        nB = joined(sB, pB, sA, pA, kA, self.ends[B]).T               # (kA+1, kB+1)
        k = self._pick(nA, nB, lengths[A], lengths[B])
        if k is None:
            return None
        i, j = divmod(k, kB + 1)
        return rA[:i] + rB[j:], rB[:j] + rA[i:]

    # ---------------------------------------------------------------- drivers
    def local_search(self, routes, deadline, max_moves=None, settled=()):
        """Apply improving inter-route moves (2-opt of the two changed routes after each, Or-opt of
        every changed route at each local optimum) until none improves or the deadline passes.  A pair
        of routes found without an improving move is not priced again until one of them changes;
        ``settled`` routes are known to be a local optimum among themselves (unchanged routes of a
        previous local optimum)."""
        import time

        routes = [list(r) for r in routes]
        lengths = np.array([self.length(r, x) for r, x in enumerate(routes)])
        version = [0] * self.m
        checked = {(A, B): (0, 0) for A in settled for B in settled if A != B}   # fruitless pricings
        oropted = [0 if r in settled else -1 for r in range(self.m)]           # version at the last Or-opt
        moves = 0
        limit = max_moves if max_moves is not None else 200 * (sum(map(len, routes)) + 1)
        improved = True
        while improved and moves < limit:
            improved = False
            if deadline is not None and time.perf_counter() > deadline:
                break
            order = [int(v) for v in np.argsort(-lengths, kind="stable")]
            for A in order:
                for B in order:
                    if A == B or checked.get((A, B)) == (version[A], version[B]):
                        continue
                    if deadline is not None and time.perf_counter() > deadline:
                        return routes, lengths
                    ops = (self.relocate, self.exchange, self.two_opt_star) if A < B else (self.relocate,)
                    for op in ops:
                        mv = op(A, B, routes, lengths)
                        if mv is None:
                            continue
                        routes[A] = self.polish(A, mv[0])
                        routes[B] = self.polish(B, mv[1])
                        lengths[A] = self.length(A, routes[A])
                        lengths[B] = self.length(B, routes[B])
                        version[A] += 1
                        version[B] += 1
                        moves += 1
                        improved = True
                        break
                    if improved:
                        break
                    checked[(A, B)] = (version[A], version[B])
                if improved:
                    break
            if not improved:              # a local optimum of the inter-route moves: Or-opt changed routes
                for r in range(self.m):
                    if oropted[r] == version[r]:
                        continue
                    new = self.polish(r, routes[r], oropt=True)
                    if new != routes[r]:
                        routes[r] = new
                        lengths[r] = self.length(r, new)
                        version[r] += 1
                        improved = True
                    oropted[r] = version[r]
        return routes, lengths

    def recreate(self, routes, lengths, goals, rng):
        """Insert ``goals`` one by one (random order): min-max at the cheapest position that does not
        raise the longest route (else the one that raises it least), min-sum at the cheapest one."""
        for g in rng.permutation(np.asarray(goals, dtype=np.int64)):
            top = float(lengths.max())
            best = None
            for r in range(self.m):
                pos, cost = self.insertion(r, routes[r], [int(g)])
                new = lengths[r] + float(cost[0])
                cand = (max(new, top), float(cost[0])) if self.minmax else (float(cost[0]), 0.0)
                if best is None or cand < best[0]:
                    best = (cand, r, int(pos[0]), new)
            _, r, p, new = best
            routes[r].insert(p, int(g))
            lengths[r] = new
        return routes, lengths

    def ruin(self, routes, lengths, rng, goal_list):
        """Remove a seeded random part: the goals nearest to a random goal (radial ruin), or a random
        half of the longest route's goals."""
        routes = [list(r) for r in routes]
        n = len(goal_list)
        if rng.random() < 0.5 or not self.minmax:
            c = goal_list[int(rng.integers(n))]
            q = int(rng.integers(2, max(3, min(n, 4 + n // 4)) + 1))
            near = np.asarray(goal_list)[np.argsort(self.D[c, goal_list], kind="stable")[:q]]
            out = set(int(v) for v in near)
        else:
            L = int(np.argmax(lengths))
            mine = routes[L]
            q = max(1, int(np.ceil(len(mine) * rng.uniform(0.3, 0.7))))
            out = set(int(v) for v in rng.choice(mine, size=min(q, len(mine)), replace=False)) if mine else set()
        routes = [[v for v in r if v not in out] for r in routes]
        lengths = np.array([self.length(r, x) for r, x in enumerate(routes)])
        return routes, lengths, sorted(out)

    def iterated(self, routes, deadline, rng, perturbations, stall, stop_at=None, threshold=0.0):
        """Local search, then ruin-and-recreate + local search from the current routes while time and
        the perturbation budget remain; the best routes seen are returned.  The current routes move to
        a new local optimum that is better than them or within ``threshold`` (relative) of the best
        objective (record-to-record travel); ``threshold = 0`` always restarts from the best."""
        import time

        best, blen = self.local_search(routes, deadline)
        bkey = self.key(blen)
        cur_r, cur_l, ckey = best, blen, bkey
        goal_list = [g for r in best for g in r]
        done = idle = 0
        while goal_list and done < perturbations and idle < stall and (
                deadline is None or time.perf_counter() < deadline):
            if stop_at is not None and bkey[0] <= stop_at + self.tol:
                break
            done += 1
            idle += 1
            cur, clen, out = self.ruin(cur_r, cur_l, rng, goal_list)
            cur, clen = self.recreate(cur, clen, out, rng)
            same = {r for r in range(self.m) if cur[r] == cur_r[r]}
            cur, clen = self.local_search(cur, deadline, settled=same)
            k = self.key(clen)
            if self.better(k, ckey) or k[0] <= bkey[0] * (1.0 + threshold):
                cur_r, cur_l, ckey = cur, clen, k
            if self.better(k, bkey):
                best, blen, bkey, idle = cur, clen, k, 0
        return best, blen, done
