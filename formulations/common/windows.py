"""Window intervals along a path, the interval GREEDY, and the O(m) timeline flow network.

A *window interval* is a maximal stretch ``[start, end]`` of a path (indexed by distance from the
origin, ``0 <= start < end <= L``) along which one landmark is visible (Deng, Milios, Mirzaian §2).
Tracking ``k`` landmarks at every point of the path means choosing windows so that the robot can
always switch from a window to an overlapping one: ``k`` internally vertex-disjoint origin→goal
paths in the interval graph (§3).

This module holds the machinery every window model shares:

* :class:`WindowIntervals` — validated arrays ``landmark``, ``start``, ``end`` and the path length;
* :meth:`WindowIntervals.greedy` — the paper's GREEDY (§3, optimal by Theorem 3.1), O(m log m);
* :meth:`WindowIntervals.timeline_network` — a min-cost-flow network with one node per distinct
  endpoint and O(m) arcs whose optimal flows are exactly the optimal window selections (instead of
  the node-split interval graph, which has as many arcs as overlapping pairs);
* :meth:`WindowIntervals.coverage_gap` — the first stretch covered by fewer than ``k`` windows
  (the infeasibility certificate: those windows form a vertex cut of size < k).

Intervals are closed: two windows that touch at a point overlap, and the switch happens there.

References
----------
.. [1] X. Deng, E. Milios, A. Mirzaian, "Landmark Selection Strategies for Path Execution",
   §2 (definitions), §3 (GREEDY), Appendix A (proof of Theorem 3.1).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass
from functools import cached_property
from typing import Any, Hashable, Iterable, Sequence

import numpy as np

from solvers.forms import FlowNetwork

__all__ = ["WindowIntervals", "Schedule", "random_windows"]


@dataclass(frozen=True, eq=False)
class WindowIntervals:
    """Window intervals of landmarks along a path of length ``length``.

    Parameters
    ----------
    landmark : array_like, shape (m,)
        The landmark of each window (any hashable labels).
    start, end : array_like, shape (m,)
        Window endpoints as distances from the origin, ``0 <= start < end <= length``.
    length : float
        Path length ``L`` (the goal is at ``L``).

    Raises
    ------
    ValueError
        ``start >= end``, an endpoint outside ``[0, L]`` or not finite, two windows of one landmark
        that overlap (windows are maximal, so they cannot), or an empty set.

    Examples
    --------
    >>> w = WindowIntervals.from_tuples([("L1", 0, 4), ("L2", 3, 10), ("L3", 0, 10)])
    >>> w.m, w.length
    (3, 10.0)
    >>> w.greedy(1)
    [[2]]
    >>> w.greedy(2)
    [[2], [0, 1]]
    """
    landmark: np.ndarray
    start: np.ndarray
    end: np.ndarray
    length: float

    def __post_init__(self) -> None:
        lm = np.asarray(self.landmark, dtype=object).ravel()
        s = np.asarray(self.start, dtype=float).ravel()
        e = np.asarray(self.end, dtype=float).ravel()
        if not (lm.size == s.size == e.size):
            raise ValueError(f"windows: landmark, start and end differ in length ({lm.size}, {s.size}, {e.size})")
        if s.size == 0:
            raise ValueError("windows: no window intervals given")
        for name, arr in (("start", s), ("end", e)):
            bad = np.flatnonzero(~np.isfinite(arr))
            if bad.size:
                i = int(bad[0])
                raise ValueError(f"windows[{i}].{name} = {arr[i]} is not finite")
        L = float(self.length)
        if not np.isfinite(L) or L <= 0:
            raise ValueError(f"length must be a positive finite number, got {self.length}")
        bad = np.flatnonzero(s >= e)
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"windows[{i}] = ({lm[i]!r}, {s[i]}, {e[i]}): start must be < end")
        bad = np.flatnonzero((s < 0) | (e > L))
        if bad.size:
            i = int(bad[0])
            raise ValueError(f"windows[{i}] = ({lm[i]!r}, {s[i]}, {e[i]}) lies outside the path [0, {L}]")
        # windows of one landmark are maximal, hence pairwise disjoint
        codes = _codes(lm)
        order = np.lexsort((s, codes))
        same = codes[order][1:] == codes[order][:-1]
        clash = same & (s[order][1:] <= e[order][:-1])
        if clash.any():
            i, j = int(order[:-1][clash][0]), int(order[1:][clash][0])
            raise ValueError(f"windows[{i}] and windows[{j}] of landmark {lm[i]!r} overlap "
                             f"([{s[i]}, {e[i]}] and [{s[j]}, {e[j]}]); merge them into one maximal window")
        for name, arr in (("landmark", lm), ("start", s), ("end", e)):
            if name != "landmark":
                arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "length", L)

    # ------------------------------------------------------------------ construction
    @classmethod
    def from_tuples(cls, windows: Iterable[Sequence[Any]], length: float | None = None,
                    landmarks: Iterable[Hashable] | None = None) -> "WindowIntervals":
        """Build from ``(landmark, start, end)`` tuples; ``length=None`` takes the largest end.

        ``landmarks``, when given, is the set of known landmarks: a window naming another one is an
        error.
        """
        rows = [tuple(w) for w in windows]
        for i, w in enumerate(rows):
            if len(w) != 3:
                raise ValueError(f"windows[{i}] = {w!r} must be a (landmark, start, end) triple")
        if not rows:
            raise ValueError("windows: no window intervals given")
        lm = [w[0] for w in rows]
        if landmarks is not None:
            known = set(landmarks)
            for i, x in enumerate(lm):
                if x not in known:
                    raise ValueError(f"windows[{i}] names landmark {x!r}, which is not in landmarks")
        try:
            s = np.array([float(w[1]) for w in rows])
            e = np.array([float(w[2]) for w in rows])
        except (TypeError, ValueError) as exc:
            raise ValueError(f"windows: start and end must be numbers ({exc})") from None
        finite = e[np.isfinite(e)]
        L = (float(finite.max()) if finite.size else float("nan")) if length is None else length
        arr = np.empty(len(lm), dtype=object)
        arr[:] = lm
        return cls(arr, s, e, L)

    @property
    def m(self) -> int:
        """Number of windows."""
        return int(self.start.size)

    def tuples(self) -> list[tuple[Any, float, float]]:
        """The windows as ``(landmark, start, end)`` tuples."""
        return [(l, float(a), float(b)) for l, a, b in zip(self.landmark, self.start, self.end)]

    # ------------------------------------------------------------------ coverage
    def breakpoints(self) -> np.ndarray:
        """Sorted distinct endpoints, including 0 and ``L``: the primitive intervals' ends."""
        return np.unique(np.concatenate([[0.0, self.length], self.start, self.end]))

    def coverage(self, subset: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """``(breakpoints, count)``: ``count[r]`` windows cover the primitive interval
        ``[breakpoints[r], breakpoints[r+1]]``."""
        x = self.breakpoints()
        s, e = self.start, self.end
        if subset is not None:
            s, e = s[subset], e[subset]
        delta = np.zeros(x.size)
        np.add.at(delta, np.searchsorted(x, s), 1)
        np.add.at(delta, np.searchsorted(x, e), -1)
        return x, np.cumsum(delta)[:-1]

    def coverage_gap(self, k: int) -> tuple[float, float] | None:
        """The first primitive stretch ``(a, b)`` covered by fewer than ``k`` windows, or None."""
        x, count = self.coverage()
        low = np.flatnonzero(count < k)
        if low.size == 0:
            return None
        r = int(low[0])
        # extend over consecutive deficient primitive intervals
        stop = r
        while stop + 1 < count.size and count[stop + 1] < k:
            stop += 1
        return float(x[r]), float(x[stop + 1])

    def covering(self, point: float) -> np.ndarray:
        """Indices of the windows that contain ``point`` (closed intervals)."""
        return np.flatnonzero((self.start <= point) & (self.end >= point))

    def overlap_arcs(self) -> tuple[np.ndarray, np.ndarray]:
        """Arcs ``u → v`` of the interval graph: ``v`` overlaps ``u`` and ends later
        (``start_v <= end_u < end_v``), found by one sweep in O(m log m + arcs)."""
        by_start = np.argsort(self.start, kind="stable").tolist()
        by_end = np.argsort(self.end, kind="stable").tolist()
        start, end = self.start.tolist(), self.end.tolist()
        active: dict[int, None] = {}
        tails: list[int] = []
        heads: list[int] = []
        ptr, m = 0, self.m
        for u in by_end:
            t = end[u]
            while ptr < m and start[by_start[ptr]] <= t:
                active[by_start[ptr]] = None
                ptr += 1
            del active[u]
            for v in active:
                if end[v] > t:
                    tails.append(u)
                    heads.append(v)
        return np.array(tails, dtype=np.int64), np.array(heads, dtype=np.int64)

    # ------------------------------------------------------------------ GREEDY
    def greedy(self, k: int, subset: np.ndarray | None = None) -> list[list[int]] | None:
        """The paper's GREEDY (§3): ``k`` chains of windows covering ``[0, L]``, or None.

        Keep the ``k`` tracked windows in a heap by right end; the one that leaves sight first is
        replaced by the visible unused window that stays longest.  Optimal (fewest windows) by
        Theorem 3.1; returns None when fewer than ``k`` chains exist.  O(m log m).

        Parameters
        ----------
        k : int
            Landmarks to track at every point.
        subset : array_like of int, optional
            Restrict to these window indices.

        Returns
        -------
        list of list of int or None
            Chain ``i`` lists window indices in the order they are tracked.
        """
        idx = np.arange(self.m) if subset is None else np.asarray(subset, dtype=np.int64)
        s, e = self.start[idx], self.end[idx]
        by_start = np.argsort(s, kind="stable")
        # rank windows by decreasing end so an int heap keyed by rank pops the longest-visible one
        rank_order = np.lexsort((np.arange(e.size), -e))
        rank_of = np.empty(e.size, dtype=np.int64)
        rank_of[rank_order] = np.arange(e.size)
        starts_sorted = s[by_start].tolist()
        rank_sorted = rank_of[by_start].tolist()
        ends = e.tolist()
        L = self.length
        chains: list[list[int]] = [[] for _ in range(k)]
        tracked = [(0.0, c) for c in range(k)]  # (right end, chain) — origin has value 0
        cand: list[int] = []
        ptr, m = 0, len(starts_sorted)
        order = rank_order.tolist()
        push, pop = heapq.heappush, heapq.heappop
        while tracked[0][0] < L:
            r, c = tracked[0]
            while ptr < m and starts_sorted[ptr] <= r:
                push(cand, rank_sorted[ptr])
                ptr += 1
            if not cand:
                return None
            j = order[pop(cand)]
            if ends[j] <= r:
                return None
            chains[c].append(j)
            heapq.heapreplace(tracked, (ends[j], c))
        return [[int(idx[j]) for j in ch] for ch in chains]

    # ------------------------------------------------------------------ flow network
    def timeline_network(self, k: int, cost: np.ndarray | None = None) -> FlowNetwork:
        """The O(m)-arc min-cost-flow network of "track k landmarks everywhere".

        One node per breakpoint ``x_0 = 0 < x_1 < ... < x_N = L``; window ``w`` is an arc
        ``x(start_w) → x(end_w)`` of capacity 1 and cost ``cost[w]``; free backward arcs
        ``x_{r+1} → x_r`` (capacity k) let a chain switch to any window that started earlier; supply
        ``k`` at ``0`` and ``-k`` at ``L``.  Arcs ``0 .. m-1`` are the windows (same order).

        Any flow of value k crosses every primitive interval on at least k distinct window arcs, so
        its windows cover the path k times, and k-fold coverage decomposes into k chains (GREEDY on
        the chosen windows finds them); conversely k chains give a flow of the same cost.  Hence
        the optimal flows are exactly the optimal window selections.
        """
        x = self.breakpoints()
        N = x.size
        tail = np.searchsorted(x, self.start)
        head = np.searchsorted(x, self.end)
        back = np.arange(N - 1)
        tails = np.concatenate([tail, back + 1])
        heads = np.concatenate([head, back])
        cap = np.concatenate([np.ones(self.m), np.full(N - 1, float(k))])
        w = np.ones(self.m) if cost is None else np.asarray(cost, dtype=float)
        weight = np.concatenate([w, np.zeros(N - 1)])
        supply = np.zeros(N)
        supply[0], supply[-1] = k, -k
        return FlowNetwork(N, tails, heads, cap, weight, supply, node_labels=x)

    def schedule(self, chains: Sequence[Sequence[int]]) -> "Schedule":
        """The schedule of ``chains``: window ``j`` of a chain is tracked from the end of the
        previous window (0 for the first) to its own end (clipped at ``L``).  O(k · n log n)."""
        ends = [np.minimum(self.end[np.asarray(ch, dtype=np.int64)], self.length) for ch in chains]
        cuts = np.unique(np.concatenate([[0.0]] + ends))
        mids = 0.5 * (cuts[:-1] + cuts[1:])
        # the piece of chain c active at each mid: the first window whose (clipped) end is >= mid
        active = [np.asarray(ch, dtype=np.int64)[np.minimum(np.searchsorted(e, mids), len(ch) - 1)]
                  for ch, e in zip(chains, ends) if len(ch)]
        per_stretch = np.stack(active, axis=1) if active else np.zeros((mids.size, 0), dtype=np.int64)
        return Schedule(cuts, per_stretch, self)


@dataclass(frozen=True, eq=False)
class Schedule:
    """Which landmarks are tracked on each stretch of the path (the paper's Fig. 2).

    Attributes
    ----------
    breaks : numpy.ndarray, shape (n + 1,)
        Stretch boundaries ``0 = x_0 < ... < x_n = L``.
    tracked : numpy.ndarray of int, shape (n, k)
        ``tracked[r]`` are the window indices tracked on ``[x_r, x_{r+1}]`` (one per chain).
    windows : WindowIntervals
        The windows the schedule refers to.
    """
    breaks: np.ndarray
    tracked: np.ndarray
    windows: WindowIntervals

    @cached_property
    def stretches(self) -> tuple:
        """``(start, end, landmarks, window indices)`` for each stretch."""
        labels = self.windows.landmark[self.tracked].tolist() if self.tracked.size else [()] * (self.breaks.size - 1)
        return tuple(zip(self.breaks[:-1].tolist(), self.breaks[1:].tolist(), map(tuple, labels),
                         map(tuple, self.tracked.tolist())))

    def __str__(self) -> str:
        lines = [f"{'from':>10} {'to':>10}  landmarks"]
        for a, b, lms, _ in self.stretches:
            lines.append(f"{a:10.4g} {b:10.4g}  {', '.join(map(str, lms))}")
        return "\n".join(lines)

    def switches(self) -> list[tuple[float, Any, Any]]:
        """``(position, from landmark, to landmark)`` for each switch."""
        out = []
        for (a0, b0, l0, w0), (a1, b1, l1, w1) in zip(self.stretches[:-1], self.stretches[1:]):
            gone = [l for l, w in zip(l0, w0) if w not in w1]
            new = [l for l, w in zip(l1, w1) if w not in w0]
            for g, n in zip(gone, new):
                out.append((b0, g, n))
        return out

    def plot(self, ax=None, title: str | None = None):
        """Draw the windows as horizontal segments, one row per landmark, with the tracked parts
        drawn bold (the paper's Fig. 2)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(8, 3))
        W = self.windows
        labels = list(dict.fromkeys(W.landmark.tolist()))
        row = {l: i for i, l in enumerate(labels)}
        for i, (l, a, b) in enumerate(zip(W.landmark, W.start, W.end)):
            ax.plot([a, b], [row[l], row[l]], color="0.75", lw=2, solid_capstyle="butt",
                    label="window interval" if i == 0 else None)
        cmap = plt.get_cmap("tab10")
        first = True
        for a, b, lms, ws in self.stretches:
            for l, w in zip(lms, ws):
                ax.plot([a, b], [row[l], row[l]], color=cmap(row[l] % 10), lw=5, solid_capstyle="butt",
                        label="tracked" if first else None)
                first = False
        for i, (pos, _, _) in enumerate(self.switches()):
            ax.axvline(pos, color="0.5", ls=":", lw=0.8, label="switch" if i == 0 else None)
        ax.set_yticks(range(len(labels)))
        ax.set_yticklabels([str(l) for l in labels])
        ax.set_xlim(0, W.length)
        ax.set_xlabel("distance along the path (m)")
        ax.set_ylabel("landmark (window row, —)")
        used = len({int(w) for *_, ws in self.stretches for w in ws})
        ax.set_title(title or f"tracked landmarks (bold): {used} windows, "
                              f"{len(self.switches())} switches")
        ax.legend(fontsize=8, loc="upper right", framealpha=0.85)
        ax.figure.tight_layout()  # the x label inside the figure
        return ax


def _codes(labels: np.ndarray) -> np.ndarray:
    table: dict[Any, int] = {}
    return np.fromiter((table.setdefault(l, len(table)) for l in labels.tolist()), dtype=np.int64,
                       count=labels.size)


def random_windows(m: int, length: float = 1000.0, coverage: float = 8.0, min_coverage: int = 3,
                   seed: int | None = None) -> WindowIntervals:
    """Random window intervals for tests and benchmarks.

    ``m`` windows on ``[0, length]``: a backbone of ``min_coverage`` staggered tilings (so every
    point is seen by at least ``min_coverage`` windows and ``k <= min_coverage`` is feasible) and the
    rest of exponential length with ``coverage`` windows over a point on average; windows are
    assigned to landmarks so that windows of one landmark never overlap (interval colouring).

    Examples
    --------
    >>> w = random_windows(200, seed=1)
    >>> w.m
    200
    >>> w.coverage_gap(3) is None
    True
    >>> random_windows(30000, seed=30000).coverage_gap(3) is None  # the demo's instance
    True
    """
    rng = np.random.default_rng(seed)
    mean = coverage * length / m
    tile = min(2.0 * mean, length)
    per_tiling = int(np.ceil(length / (0.8 * tile)))
    back_s, back_e = [], []
    interior = np.ones(per_tiling, bool)
    interior[[0, -1]] = False  # the first tile starts at 0 and the last ends at `length`, exactly
    for c in range(min_coverage):
        offsets = np.arange(per_tiling) * (length - tile) / max(per_tiling - 1, 1)
        # consecutive tiles overlap by >= 0.1 tile: offsets are <= 0.8 tile apart, jitter < 0.1 tile
        # (an index mask, not `offsets < length - tile`: rounding made the last tile end short of
        # `length`, a gap that made random_windows(30000, seed=30000) infeasible for k = 1)
        jitter = rng.uniform(0, 0.1 * tile, per_tiling) * interior
        starts_c = offsets - jitter
        starts_c[-1] = length - tile
        back_s.append(starts_c)
        back_e.append(np.minimum(starts_c + tile, length) if per_tiling > 1 else starts_c + tile)
    bs, be = np.concatenate(back_s), np.concatenate(back_e)
    rest = m - bs.size
    if rest < 0:
        raise ValueError(f"m = {m} is too small for min_coverage = {min_coverage} (needs {bs.size})")
    lengths = np.minimum(rng.exponential(mean, rest) + 0.05 * mean, 0.5 * length)
    starts = rng.uniform(0.0, length - lengths)
    s = np.concatenate([bs, starts])
    e = np.concatenate([be, starts + lengths])
    order = np.argsort(s, kind="stable")
    free_at: list[tuple[float, int]] = []
    labels = np.empty(m, dtype=object)
    count = 0
    for j in order.tolist():
        if free_at and free_at[0][0] < s[j]:
            _, lid = heapq.heappop(free_at)
        else:
            lid = count
            count += 1
        labels[j] = f"L{lid}"
        heapq.heappush(free_at, (float(e[j]), lid))
    return WindowIntervals(labels, s, e, float(length))
