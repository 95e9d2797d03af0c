r"""Weighted landmark selection: track ``k`` landmarks at every point of a path at least cost.

Deng, Milios and Mirzaian's weighted LSP (§2, §4–§7).  Window intervals (maximal stretches of the
path from which a landmark is visible) cut the path at their sorted endpoints
``x_0 = 0 < x_1 < ... < x_P = L`` into *primitive intervals* ``[x_r, x_{r+1}]``.  A *schedule*
assigns to every primitive interval ``k`` distinct landmarks visible over all of it.  Its cost is

.. math::

    \underbrace{\sum_{r} \sum_{l \in S_r} c_l\, u_r}_{\text{tracking}}
    + \underbrace{\sum_{r} \sum_{l \in S_r \setminus S_{r-1}} d_l}_{\text{detection}},
    \qquad S_{-1} = \emptyset,

with ``d_l`` the detection (acquisition) cost, ``c_l`` the tracking cost and ``u_r`` the length
``x_{r+1} - x_r`` (``tracking="length"``, §4) or 1 (``tracking="interval"``: the cost is "incurred
every time an endpoint is passed", as in the §7 implementation).

Methods (``LandmarkSelection.methods()``)

``"sweep"`` (§4, ``k = 1``)
    The O(m²) sweep over window endpoints with type-1 (end-to-middle) and type-2 (middle-to-end)
    switch costs ``s1(i, j)``, ``s2(i, j)`` and the backtracking trick.  Exact (Theorem 4.1) when the
    switch costs are the detection costs of the landmark switched to (the default).
``"combination"`` (§5)
    Shortest path through a layered graph: one vertex per selection of ``k`` landmarks visible over
    a primitive interval, edges between selections of consecutive intervals that differ by at most
    ``max_changes`` landmarks (the paper: 1), plus an optional undesirability ``U(selection, interval)``
    (built in: the bearing dilution of precision, :func:`bearing_dilution_of_precision`) and
    threshold.  Exponential in ``k``.
any flow back-end (``"ssp"``, ``"networkx"``, ...) and any LP/MILP back-end (``"highs"``, ...)
    The min-cost flow network of §6 / Fig. 5: an *interval sub-path* per window, switch arcs,
    source ``S → x_0`` (capacity ``k``), ``x_0 →`` windows starting at the origin (detection cost),
    windows ending at the goal ``→ x_{m+1} → T``; flow value ``k``.  Polynomial in ``k``.

Which methods agree (tested on random instances with hypothesis):

* ``switch_back=True`` (the default: the §6 network "in the most general case"): every schedule is
  a flow of the same cost and back, so **flow = combination with ``max_changes=k`` and U ≡ 0 =
  the exact optimum**; for ``k = 1`` **sweep = flow** (with the default switch costs).
  ``combination`` with the paper's ``max_changes=1`` equals them whenever no two windows start or
  end at the same interior endpoint (the paper's general-position assumption, §2); otherwise it can
  only be worse: ``combination(max_changes=1) >= flow``.
* ``switch_back=False`` is the paper's §7 network, which omits the arcs that switch to a landmark
  observable earlier than the one abandoned.  It is a restriction, so its optimum is ``>=`` the
  ``switch_back=True`` optimum; the model's ``verify`` enforces the same rule, and sweep and
  combination (which allow every switch) apply only to ``switch_back=True``.
* uniform costs (``d_l = δ``, ``c_l = c``): the optimum is ``δ · (fewest windows)`` ``+ k c L`` (or
  ``k c P`` per interval), i.e. :class:`~formulations.disjoint_paths.KDisjointPaths` on the same
  windows (GREEDY, §3) scaled and shifted.

References
----------
.. [1] X. Deng, E. Milios, A. Mirzaian, "Landmark Selection Strategies for Path Execution",
   §2 (definitions), §4 (k = 1 sweep, Theorem 4.1), §5 (combination shortest path), §6 (min-cost
   flow, Fig. 5), §7 (implementation and the example of Figs. 6–8).
.. [2] K. Sutherland, W. Thompson, "Localizing in unstructured environments: dealing with the
   errors", IEEE Trans. Robotics and Automation 10(6), 1994 (how landmark geometry magnifies
   bearing errors; the dilution of precision used as U).
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import Any, Callable, Hashable, Sequence

import numpy as np

from solvers import FlowNetwork, LinearProgram, Model, Result, Status, Verdict, flow_to_lp, method

from .common.validation import check_int
from .windows import WindowIntervals

__all__ = ["LandmarkSelection", "LandmarkSchedule", "CoverageGap", "bearing_dilution_of_precision",
           "paper_example"]

TRACKING_MODES = ("length", "interval")


# ====================================================================== solution and certificate
@dataclass(frozen=True, eq=False)
class LandmarkSchedule:
    """The landmarks tracked over each primitive interval, with its cost.

    Attributes
    ----------
    endpoints : numpy.ndarray, shape (P + 1,)
        Sorted window endpoints ``x_0 = 0 < ... < x_P = L`` (distance from the origin).
    tracked : numpy.ndarray of int, shape (P, k)
        ``tracked[r]`` are the indices (into ``landmark_names``) of the landmarks tracked over
        ``[x_r, x_{r+1}]``; a landmark keeps its column while it is tracked.
    landmark_names : tuple
        Landmark labels.
    total_cost, detection_cost, tracking_cost : float
        Filled in by the model that built the schedule (``verify`` recomputes them).
    path, landmark_positions, obstacles : optional
        Scene geometry, for :meth:`plot`.
    """

    endpoints: np.ndarray
    tracked: np.ndarray
    landmark_names: tuple
    total_cost: float = math.nan
    detection_cost: float = math.nan
    tracking_cost: float = math.nan
    path: np.ndarray | None = field(default=None, repr=False)
    landmark_positions: np.ndarray | None = field(default=None, repr=False)
    obstacles: tuple = field(default=(), repr=False)

    @property
    def k(self) -> int:
        """Landmarks tracked at every point."""
        return int(self.tracked.shape[1])

    def rows(self) -> list[tuple[int, int, tuple]]:
        """``(from endpoint, to endpoint, landmark labels)`` per primitive interval (Fig. 8)."""
        names = self.landmark_names
        return [(r, r + 1, tuple(names[j] for j in row)) for r, row in enumerate(self.tracked.tolist())]

    def table(self) -> str:
        """The schedule as the paper's Fig. 8 table.

        Examples
        --------
        >>> s = LandmarkSchedule(np.array([0., 1., 2.]), np.array([[0, 1], [0, 2]]), ("L1", "L2", "L7"))
        >>> print(s.table())
        From      To        Track
        endpoint  endpoint  Landmarks
        0         1         (L1 L2)
        1         2         (L1 L7)
        """
        lines = ["From      To        Track", "endpoint  endpoint  Landmarks"]
        for a, b, lms in self.rows():
            lines.append(f"{a:<10d}{b:<10d}({' '.join(map(str, lms))})")
        return "\n".join(lines)

    def __str__(self) -> str:
        return (self.table() + f"\ncost {self.total_cost:.6g} = detection {self.detection_cost:.6g}"
                f" + tracking {self.tracking_cost:.6g}")

    def plot(self, ax=None, title: str | None = None):
        """Draw the schedule like the paper's Fig. 7: from each endpoint on the path, dotted lines to
        the landmarks tracked over the primitive interval that starts there.  Without scene geometry
        it draws a timeline (one row per landmark, tracked stretches bold)."""
        import matplotlib.pyplot as plt

        if ax is None:
            _, ax = plt.subplots(figsize=(7, 5))
        cmap = plt.get_cmap("tab10")
        names = self.landmark_names
        if self.path is None or self.landmark_positions is None:
            used = sorted(set(self.tracked.ravel().tolist()))
            row = {l: i for i, l in enumerate(used)}
            x = self.endpoints
            for r, sel in enumerate(self.tracked.tolist()):
                for l in sel:
                    ax.plot([x[r], x[r + 1]], [row[l]] * 2, color=cmap(l % 10), lw=6, solid_capstyle="butt")
            ax.set_yticks(range(len(used)))
            ax.set_yticklabels([str(names[l]) for l in used])
            ax.set_xlabel("distance along the path")
            ax.set_title(title or "tracked landmarks")
            return ax
        from .geometry.windows import path_points

        for ob in self.obstacles:
            xs, ys = ob.exterior.xy
            ax.fill(xs, ys, color="0.8", ec="0.4")
        P = np.asarray(self.path)
        ax.plot(P[:, 0], P[:, 1], "k-", lw=2)
        pts = path_points(P, self.endpoints)
        Q = np.asarray(self.landmark_positions)
        for r, sel in enumerate(self.tracked.tolist()):
            for l in sel:
                ax.plot([pts[r, 0], Q[l, 0]], [pts[r, 1], Q[l, 1]], ":", color=cmap(l % 10), lw=1)
        ax.plot(pts[:, 0], pts[:, 1], "k.", ms=6)
        for r, (px, py) in enumerate(pts[:, :2]):
            ax.annotate(str(r), (px, py), textcoords="offset points", xytext=(0, -11), fontsize=7, ha="center")
        used = set(self.tracked.ravel().tolist())
        for l, (qx, qy) in enumerate(Q[:, :2]):
            ax.plot(qx, qy, "^", color=cmap(l % 10) if l in used else "0.6", ms=8)
            ax.annotate(str(names[l]), (qx, qy), textcoords="offset points", xytext=(4, 4), fontsize=8)
        ax.set_aspect("equal")
        ax.set_title(title or f"landmark schedule, k = {self.k}, cost {self.total_cost:.4g}")
        return ax


@dataclass(frozen=True)
class CoverageGap:
    """Certificate of infeasibility: over ``[start, end]`` fewer than ``k`` landmarks are visible.

    Attributes
    ----------
    start, end : float
        The stretch of the path (distance from the origin).
    visible : tuple
        Labels of the landmarks that see the middle of the stretch (fewer than ``k``).
    k : int
        Landmarks required.
    """

    start: float
    end: float
    visible: tuple
    k: int


# ====================================================================== undesirability
def bearing_dilution_of_precision(landmarks: np.ndarray, robot: np.ndarray, cap: float = 1e6) -> np.ndarray:
    r"""Dilution of precision of a position fix from bearings to the selected landmarks.

    With absolute bearings ``θ_i`` (a compass) to landmarks at distance ``d_i``, the fix's Jacobian
    has rows ``h_i = (-\sin θ_i, \cos θ_i) / d_i`` and the position error per radian of bearing error is

    .. math:: \operatorname{DOP} = \sqrt{\operatorname{tr}\,(H^\top H)^{-1}} .

    It is large when the landmarks and the robot are nearly collinear (the badly conditioned
    selections of §5) and when the landmarks are far.  One landmark (``k = 1``, range and bearing)
    gives ``d``, the cross-range error per radian.  Singular geometries give ``cap``.

    Parameters
    ----------
    landmarks : array_like, shape (..., k, 2)
        Landmark positions of each selection.
    robot : array_like, shape (..., 2)
        Robot positions (broadcast against the selections).
    cap : float
        Value returned for singular or degenerate geometries.

    Returns
    -------
    numpy.ndarray, shape (...)

    Examples
    --------
    >>> round(float(bearing_dilution_of_precision([[10, 0], [0, 10]], [0, 0])), 6)
    14.142136
    >>> float(bearing_dilution_of_precision([[10, 0], [20, 0]], [0, 0]))  # collinear: no fix
    1000000.0

    References
    ----------
    Deng, Milios, Mirzaian §5 (usefulness of a selection), after Sutherland & Thompson (1994).
    """
    Lm = np.asarray(landmarks, dtype=float)[..., :2]
    X = np.asarray(robot, dtype=float)[..., :2]
    v = Lm - X[..., None, :]
    d2 = np.einsum("...i,...i->...", v, v)
    if Lm.shape[-2] == 1:
        out = np.sqrt(d2[..., 0])
        return np.where(d2[..., 0] > 0, out, cap)
    with np.errstate(divide="ignore", invalid="ignore"):
        h = np.stack([-v[..., 1], v[..., 0]], -1) / d2[..., None]
        M = np.einsum("...ki,...kj->...ij", h, h)
        det = M[..., 0, 0] * M[..., 1, 1] - M[..., 0, 1] ** 2
        tr = M[..., 0, 0] + M[..., 1, 1]
        scale = tr * tr
        dop = np.sqrt(tr / det)
    bad = ~np.isfinite(dop) | (det <= 1e-12 * scale) | (d2.min(axis=-1) <= 0)
    return np.where(bad, cap, np.minimum(dop, cap))


# ====================================================================== the model
def _cost_vector(name: str, value: Any, labels: tuple) -> np.ndarray:
    n = len(labels)
    if isinstance(value, dict):
        missing = [l for l in labels if l not in value]
        if missing:
            raise ValueError(f"{name} has no entry for landmark {missing[0]!r}")
        arr = np.array([value[l] for l in labels], dtype=float)
    else:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise TypeError(f"{name} must be numbers (one per landmark, or a dict), got {value!r}") from None
        if arr.ndim == 0:
            arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must have one entry per landmark ({n}), got shape {arr.shape}")
    bad = np.flatnonzero(~np.isfinite(arr) | (arr < 0))
    if bad.size:
        i = int(bad[0])
        raise ValueError(f"{name}[{labels[i]!r}] = {arr[i]} must be finite and non-negative")
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class LandmarkSelection(Model):
    """The weighted landmark selection problem (LSP) on window intervals.

    Parameters
    ----------
    windows : WindowIntervals or iterable of (landmark, start, end)
        Window intervals along a path from 0 (origin) to ``windows.length`` (goal).
    k : int
        Landmarks to track at every point, ``k >= 1``.
    detection_cost, tracking_cost : float, sequence or dict
        Per landmark (aligned with ``landmarks``, or keyed by label); a scalar means uniform.
        Finite and non-negative.
    tracking : {"length", "interval"}
        Tracking cost per unit length (§4) or per primitive interval passed (§7).
    switch_back : bool
        True: every switch is allowed (the general §6 network).  False: the §7 network, which
        omits switching to a landmark whose window started earlier than the abandoned one's.
    landmarks : sequence, optional
        Landmark labels, the order of the cost arrays; default: labels in order of first appearance
        in the windows.  May include landmarks that see nothing.
    landmark_positions, path, obstacles : optional
        Scene geometry (set by :meth:`from_scene`): needed by the built-in undesirability and
        by the Fig. 7 plot.

    Raises
    ------
    ValueError
        Negative, NaN or infinite costs; ``k < 1``; a window naming an unknown landmark; bad
        windows; unknown ``tracking``.
    TypeError
        ``k`` not an integer.

    Examples
    --------
    >>> p = LandmarkSelection([("A", 0, 6), ("B", 4, 10), ("C", 0, 10)], k=1,
    ...                       detection_cost={"A": 1, "B": 1, "C": 5}, tracking_cost={"A": 0.1, "B": 0.2, "C": 0.1})
    >>> r = p.solve("sweep")
    >>> r.status.name, round(r.objective, 6)
    ('OPTIMAL', 3.4)
    >>> print(r.solution.table())
    From      To        Track
    endpoint  endpoint  Landmarks
    0         1         (A)
    1         2         (A)
    2         3         (B)
    >>> round(p.solve("ssp").objective, 6), round(p.solve("combination").objective, 6)
    (3.4, 3.4)
    >>> LandmarkSelection([("A", 0, 6), ("B", 4, 10)], k=2, detection_cost=1, tracking_cost=0).solve(
    ...     "highs").status.name
    'INFEASIBLE'
    """

    windows: WindowIntervals
    k: int
    detection_cost: Any = 1.0
    tracking_cost: Any = 0.0
    tracking: str = "length"
    switch_back: bool = True
    landmarks: tuple | None = None
    landmark_positions: np.ndarray | None = field(default=None, repr=False)
    path: np.ndarray | None = field(default=None, repr=False)
    obstacles: tuple = field(default=(), repr=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "k", check_int("k", self.k, minimum=1))
        W = self.windows
        if not isinstance(W, WindowIntervals):
            W = WindowIntervals.from_tuples(W, landmarks=self.landmarks)
            object.__setattr__(self, "windows", W)
        if self.landmarks is None:
            labels = tuple(dict.fromkeys(W.landmark.tolist()))
        else:
            labels = tuple(self.landmarks)
            if len(set(labels)) != len(labels):
                raise ValueError("landmarks must be distinct labels")
            unknown = set(W.landmark.tolist()) - set(labels)
            if unknown:
                raise ValueError(f"windows name landmark {sorted(map(str, unknown))[0]!r}, which is not in landmarks")
        object.__setattr__(self, "landmarks", labels)
        if self.tracking not in TRACKING_MODES:
            raise ValueError(f"tracking must be one of {TRACKING_MODES}, got {self.tracking!r}")
        if not isinstance(self.switch_back, (bool, np.bool_)):
            raise TypeError(f"switch_back must be a bool, got {self.switch_back!r}")
        object.__setattr__(self, "detection_cost", _cost_vector("detection_cost", self.detection_cost, labels))
        object.__setattr__(self, "tracking_cost", _cost_vector("tracking_cost", self.tracking_cost, labels))
        if self.landmark_positions is not None:
            Q = np.asarray(self.landmark_positions, dtype=float)
            if Q.ndim != 2 or Q.shape[0] != len(labels) or not np.isfinite(Q).all():
                raise ValueError(f"landmark_positions must be finite with shape ({len(labels)}, 2 or 3), got {Q.shape}")
            object.__setattr__(self, "landmark_positions", Q)
        if self.path is not None:
            object.__setattr__(self, "path", np.asarray(self.path, dtype=float))
        object.__setattr__(self, "obstacles", tuple(self.obstacles or ()))

    # ------------------------------------------------------------------ constructors
    @classmethod
    def from_scene(cls, path: Any, obstacles: Any, landmarks: Any, k: int, sensor_range: float | None = None, *,
                   detection_cost: Any = 1.0, tracking_cost: Any = 0.0, tracking: str = "length",
                   names: Sequence[Hashable] | None = None, switch_back: bool = True) -> "LandmarkSelection":
        """The LSP of a scene: window intervals computed exactly from the geometry (§2, §7).

        Parameters
        ----------
        path : array_like, shape (p, 2)
            The planned path, origin first.
        obstacles : sequence of shapely Polygon or rings
            Opaque obstacles (the path must not cross them).
        landmarks : array_like, shape (n, 2)
            Landmark positions (outside the obstacles).
        k : int
            Landmarks to track at every point.
        sensor_range : float, optional
            Largest sensing distance.
        detection_cost, tracking_cost, tracking, switch_back
            As for the class.
        names : sequence, optional
            Landmark labels (default ``"L1" .. "Ln"``).

        Examples
        --------
        >>> p = LandmarkSelection.from_scene([[0, 0], [10, 0]], [[(4, 1), (6, 1), (6, 2), (4, 2)]],
        ...                                  [[5, 4], [5, -4]], k=1, detection_cost=[1, 2])
        >>> p.windows.tuples()
        [('L1', 0.0, 3.0), ('L1', 7.0, 10.0), ('L2', 0.0, 10.0)]
        >>> p.solve("sweep").objective
        2.0
        """
        from .geometry.windows import as_polygons, validate_scene, window_intervals

        P, Q, polys, _ = validate_scene(path, landmarks, obstacles, sensor_range)
        labels = tuple(f"L{i + 1}" for i in range(len(Q))) if names is None else tuple(names)
        W = window_intervals(P, Q, polys, sensor_range, names=labels)
        return cls(W, k, detection_cost, tracking_cost, tracking, switch_back, labels, Q, P, tuple(as_polygons(polys)))

    # ------------------------------------------------------------------ derived data
    @cached_property
    def _landmark_index(self) -> np.ndarray:
        index = {l: i for i, l in enumerate(self.landmarks)}
        return np.fromiter((index[l] for l in self.windows.landmark.tolist()), dtype=np.int64,
                           count=self.windows.m)

    @cached_property
    def endpoints(self) -> np.ndarray:
        """The sorted distinct window endpoints ``x_0 = 0 < ... < x_P = L``."""
        return self.windows.breakpoints()

    @property
    def num_intervals(self) -> int:
        """``P``, the number of primitive intervals."""
        return int(self.endpoints.size - 1)

    @cached_property
    def _span(self) -> tuple[np.ndarray, np.ndarray]:
        """First and one-past-last primitive interval of each window (endpoint indices)."""
        x = self.endpoints
        return np.searchsorted(x, self.windows.start), np.searchsorted(x, self.windows.end)

    @cached_property
    def interval_unit(self) -> np.ndarray:
        """``u_r``: the tracking multiplier of each primitive interval (its length, or 1)."""
        if self.tracking == "length":
            return np.diff(self.endpoints)
        return np.ones(self.num_intervals)

    @cached_property
    def _cover(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(interval, landmark, window)`` of every window over every primitive interval it covers,
        sorted by ``(interval, landmark)``."""
        lo, hi = self._span
        count = hi - lo
        win = np.repeat(np.arange(self.windows.m), count)
        first = np.repeat(np.cumsum(count) - count, count)
        r = np.repeat(lo, count) + (np.arange(win.size) - first)
        lm = self._landmark_index[win]
        order = np.lexsort((lm, r))
        return r[order], lm[order], win[order]

    def visible(self, r: int) -> np.ndarray:
        """Indices of the landmarks visible over all of primitive interval ``r``."""
        rr, lm, _ = self._cover
        a, b = np.searchsorted(rr, [r, r + 1])
        return lm[a:b]

    def _window_of(self, r: np.ndarray, lm: np.ndarray) -> np.ndarray:
        """The window of landmark ``lm`` covering interval ``r`` (-1 when it does not see it)."""
        rr, ll, win = self._cover
        n = len(self.landmarks)
        keys = rr * n + ll
        want = np.asarray(r, dtype=np.int64) * n + np.asarray(lm, dtype=np.int64)
        pos = np.minimum(np.searchsorted(keys, want), keys.size - 1)
        return np.where(keys[pos] == want, win[pos], -1)

    # ------------------------------------------------------------------ costs and schedules
    def schedule_costs(self, tracked: np.ndarray) -> tuple[float, float]:
        """``(detection, tracking)`` cost of a ``(P, k)`` array of tracked landmark indices."""
        T = np.asarray(tracked, dtype=np.int64)
        tracking = float(np.sum(self.tracking_cost[T] * self.interval_unit[:, None]))
        new = np.ones(T.shape, dtype=bool)
        if T.shape[0] > 1:
            new[1:] = ~(T[1:, :, None] == T[:-1, None, :]).any(axis=2)
        detection = float(np.sum(self.detection_cost[T] * new))
        return detection, tracking

    def make_schedule(self, tracked: np.ndarray) -> LandmarkSchedule:
        """Wrap a ``(P, k)`` array of landmark indices as a :class:`LandmarkSchedule` with its costs
        (columns reordered so that a landmark keeps its column while tracked)."""
        T = _stable_columns(np.asarray(tracked, dtype=np.int64).reshape(self.num_intervals, self.k))
        det, trk = self.schedule_costs(T) if T.size and T.min() >= 0 else (math.nan, math.nan)
        return LandmarkSchedule(self.endpoints, T, self.landmarks, det + trk, det, trk, self.path,
                                self.landmark_positions, self.obstacles)

    def verify(self, solution: LandmarkSchedule) -> Verdict:
        """Check a schedule independently of any solver and recompute its cost.

        Checks: one row of ``k`` distinct known landmarks per primitive interval of this model, each
        visible over the whole interval (some window of it covers the interval), and with
        ``switch_back=False`` that at every endpoint the abandoned landmarks can be paired with the
        new ones so that no new window started before the one it replaces (§7).
        """
        v: list[str] = []
        T = getattr(solution, "tracked", None)
        if T is None:
            return Verdict(False, None, ("solution has no tracked landmarks",))
        T = np.asarray(T)
        P, k, n = self.num_intervals, self.k, len(self.landmarks)
        if T.shape != (P, k):
            return Verdict(False, None, (f"tracked has shape {T.shape}, expected ({P}, {k})",))
        ep = np.asarray(getattr(solution, "endpoints", self.endpoints), dtype=float)
        if ep.shape != self.endpoints.shape or not np.allclose(ep, self.endpoints):
            v.append("the schedule's endpoints are not this model's window endpoints")
        if not np.issubdtype(T.dtype, np.integer) or T.min(initial=0) < 0 or T.max(initial=0) >= n:
            return Verdict(False, None, ("tracked holds indices that are not landmarks",))
        S = np.sort(T, axis=1)
        dup = np.flatnonzero((S[:, 1:] == S[:, :-1]).any(axis=1)) if k > 1 else np.zeros(0, int)
        if dup.size:
            v.append(f"interval {int(dup[0])} tracks a landmark twice: {T[dup[0]].tolist()}")
        r = np.repeat(np.arange(P), k)
        win = self._window_of(r, T.ravel()).reshape(P, k)
        bad = np.argwhere(win < 0)
        for rr, c in bad[:5]:
            v.append(f"landmark {self.landmarks[T[rr, c]]!r} is not visible over interval {rr} "
                     f"[{self.endpoints[rr]:g}, {self.endpoints[rr + 1]:g}]")
        if not self.switch_back and not bad.size:
            start = self.windows.start
            for rr in range(1, P):
                old, new = set(win[rr - 1].tolist()), set(win[rr].tolist())
                gone = sorted(start[list(old - new)])
                came = sorted(start[list(new - old)])
                if any(a > b for a, b in zip(gone, came)):
                    v.append(f"at endpoint {rr} a landmark is switched back to (switch_back=False)")
                    break
        det, trk = self.schedule_costs(T)
        return Verdict(not v, det + trk, tuple(v))

    # ------------------------------------------------------------------ certificates
    def infeasibility_certificate(self) -> CoverageGap | None:
        """The first stretch of path seen by fewer than ``k`` landmarks, or None."""
        gap = self.windows.coverage_gap(self.k)
        if gap is None:
            return None
        mid = 0.5 * (gap[0] + gap[1])
        seen = tuple(self.windows.landmark[self.windows.covering(mid)].tolist())
        return CoverageGap(gap[0], gap[1], seen, self.k)

    def verify_certificate(self, certificate: CoverageGap) -> Verdict:
        """Valid when every landmark that sees the middle of the stretch is listed, and fewer than
        ``k`` are."""
        if not isinstance(certificate, CoverageGap):
            return Verdict(False, None, (f"not a CoverageGap: {certificate!r}",))
        v = []
        if not 0 <= certificate.start < certificate.end <= self.windows.length:
            v.append("the stretch is not part of the path")
        mid = 0.5 * (certificate.start + certificate.end)
        seen = set(self.windows.landmark[self.windows.covering(mid)].tolist())
        if seen != set(certificate.visible):
            v.append("the listed landmarks are not those that see the stretch")
        if len(seen) >= self.k:
            v.append(f"{len(seen)} landmarks see the stretch, not fewer than k = {self.k}")
        return Verdict(not v, None, tuple(v))

    def _infeasible(self, name: str) -> Result | None:
        cert = self.infeasibility_certificate()
        if cert is None:
            return None
        return Result(Status.INFEASIBLE, certificate=cert,
                      message=f"{name}: fewer than k = {self.k} landmarks see [{cert.start:g}, {cert.end:g}]")

    # ------------------------------------------------------------------ §6 flow network
    def forms(self):
        return (FlowNetwork, LinearProgram)

    def compile(self, form):
        """Compile to the §6 min-cost flow network (:meth:`flow_network`) or to its LP (every LP/MILP
        back-end).  The LP has no integrality marks: its matrix is a node–arc incidence matrix,
        totally unimodular, so the vertex solutions simplex codes return are integral."""
        if form is FlowNetwork:
            return self.flow_network()
        if form is LinearProgram:
            net, decode = self.flow_network()
            return flow_to_lp(net), decode
        raise TypeError(f"LandmarkSelection does not compile to {form.__name__}")

    def flow_network(self, switch_arcs: str | None = None) -> tuple[FlowNetwork, Callable]:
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
            switch_arcs = "hub" if self.switch_back else "pairwise"
        if switch_arcs not in ("hub", "pairwise"):
            raise ValueError(f"switch_arcs must be 'hub' or 'pairwise', got {switch_arcs!r}")
        if switch_arcs == "hub" and not self.switch_back:
            raise ValueError("switch_arcs='hub' allows every switch: it needs switch_back=True")
        P, k = self.num_intervals, self.k
        lo, hi = self._span
        m = self.windows.m
        lm = self._landmark_index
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
        tr_cost = self.tracking_cost[lm[win]] * self.interval_unit[t_of]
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
            extra_tail.append(hub[b]), extra_head.append(b), extra_cost.append(self.detection_cost[lm[w_all[b]]])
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
            if not self.switch_back:
                ok &= self.windows.start[wf] >= self.windows.start[we]
            tails, heads = tails[ok], heads[ok]
            extra_tail.append(tails), extra_head.append(heads)
            extra_cost.append(self.detection_cost[lm[w_all[heads]]])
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
        cost = np.concatenate([tr_cost, *extra_cost, [0.0], self.detection_cost[lm[first]], np.zeros(last.size), [0.0]])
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
            return self.make_schedule(tracked) if (tracked >= 0).all() else LandmarkSchedule(
                self.endpoints, tracked, self.landmarks)

        return net, decode

    # ------------------------------------------------------------------ §4 sweep
    @method("sweep", kind="exact", applies=lambda self: self.k == 1 and self.switch_back)
    def _sweep(self, *, time_limit=None, seed=None, threads=None, switch_cost_type1=None,
               switch_cost_type2=None, **options) -> Result:
        """The k = 1 sweep of §4 (type-1/type-2 switches, backtracking trick), O(m²); Theorem 4.1."""
        if options:
            raise TypeError(f"sweep takes no options {sorted(options)}")
        bad = self._infeasible("sweep")
        if bad is not None:
            return bad
        tracked, value = sweep_schedule(self, switch_cost_type1, switch_cost_type2)
        default = switch_cost_type1 is None and switch_cost_type2 is None
        return Result(Status.OPTIMAL if default else Status.FEASIBLE, solution=self.make_schedule(tracked),
                      bound=value if default else None,
                      message="sweep (Theorem 4.1: optimal)" if default else
                      f"sweep with user switch costs (its own objective {value:.6g})")

    # ------------------------------------------------------------------ §5 combination graph
    @method("combination", kind="exact", applies=lambda self: self.switch_back)
    def _combination(self, *, time_limit=None, seed=None, threads=None, undesirability=None,
                     undesirability_weight: float = 1.0, threshold: float | None = None, max_changes: int = 1,
                     samples: int = 5, **options) -> Result:
        """Shortest path over selections of k visible landmarks (§5), optional undesirability U."""
        if options:
            raise TypeError(f"combination takes no options {sorted(options)}")
        bad = self._infeasible("combination")
        if bad is not None:
            return bad
        out = combination_shortest_path(self, undesirability, undesirability_weight, threshold, max_changes,
                                        samples, time_limit)
        if out.tracked is None:
            return Result(Status.NO_SOLUTION, message=out.message)
        exact = undesirability is None and (max_changes >= self.k or out.general_position)
        return Result(Status.OPTIMAL if exact else Status.FEASIBLE, solution=self.make_schedule(out.tracked),
                      bound=out.value if exact else None, message=out.message, raw=out)

    def combination_graph_size(self, max_changes: int = 1) -> tuple[int, int]:
        """``(vertices, edges)`` of the §5 graph (selections of ``k`` visible landmarks per primitive
        interval; edges between consecutive selections sharing ``>= k - max_changes`` landmarks),
        counted without building it."""
        sels = [_selections(self.visible(r), self.k) for r in range(self.num_intervals)]
        vertices = sum(len(s) for s in sels) + 2
        edges = len(sels[0]) + len(sels[-1])
        for a, b in zip(sels[:-1], sels[1:]):
            edges += _count_edges(a, b, self.k, max_changes, len(self.landmarks))
        return vertices, edges

    # ------------------------------------------------------------------ JSON
    def to_dict(self) -> dict:
        """Plain JSON data (see :mod:`formulations.serialize`)."""
        d = {"k": self.k, "length": self.windows.length, "tracking": self.tracking,
             "switch_back": bool(self.switch_back), "landmarks": list(self.landmarks),
             "windows": [[l, a, b] for l, a, b in self.windows.tuples()],
             "detection_cost": self.detection_cost.tolist(), "tracking_cost": self.tracking_cost.tolist()}
        if self.landmark_positions is not None:
            d["landmark_positions"] = self.landmark_positions.tolist()
        if self.path is not None:
            d["path"] = self.path.tolist()
        if self.obstacles:
            d["obstacles"] = [[list(map(list, p.exterior.coords)), [list(map(list, h.coords)) for h in p.interiors]]
                              for p in self.obstacles]
        return d

    @classmethod
    def from_dict(cls, data: dict) -> "LandmarkSelection":
        """Inverse of :meth:`to_dict`."""
        from shapely.geometry import Polygon

        W = WindowIntervals.from_tuples([tuple(w) for w in data["windows"]], length=data["length"],
                                        landmarks=data["landmarks"])
        obstacles = tuple(Polygon(ext, holes) for ext, holes in data.get("obstacles", []))
        return cls(W, data["k"], data["detection_cost"], data["tracking_cost"], data.get("tracking", "length"),
                   data.get("switch_back", True), tuple(data["landmarks"]), data.get("landmark_positions"),
                   data.get("path"), obstacles)


def _stable_columns(T: np.ndarray) -> np.ndarray:
    """Reorder each row so a landmark stays in its column while it is tracked (Fig. 8 style).

    Rows that track the same set as the row before copy its order; only rows where the set changes
    (one per switch) are reordered in Python.
    """
    if T.shape[0] == 0 or T.shape[1] == 1 or T.min(initial=0) < 0:
        return T
    S = np.sort(T, axis=1)
    changed = np.ones(S.shape[0], dtype=bool)
    changed[1:] = (S[1:] != S[:-1]).any(axis=1)
    rows = S[changed].tolist()
    for i in range(1, len(rows)):
        prev, row = rows[i - 1], rows[i]
        rest = iter([x for x in row if x not in prev])
        rows[i] = [x if x in row else next(rest) for x in prev]
    return np.asarray(rows, dtype=T.dtype)[np.cumsum(changed) - 1]


# ====================================================================== §4 sweep
def sweep_schedule(model: LandmarkSelection, switch_cost_type1=None, switch_cost_type2=None):
    """The §4 sweep for ``k = 1``; returns ``(tracked (P, 1) array, optimal value of its objective)``.

    ``cost(f(i))`` is the least cost of a schedule from the origin to the finishing endpoint of
    window ``i`` that tracks ``i`` last (the backtracking trick charges tracking to ``f(i)`` and a
    later type-2 switch refunds the unused part).  At a finishing event ``f(i)`` every active
    window ``j`` gets ``cost(f(i)) + s1(i, j) + c_j d(f(i), f(j))``; at a starting event ``s(i)``
    window ``i`` gets ``min_j cost(f(j)) - c_j d(s(i), f(j)) + s2(j, i) + c_i d(s(i), f(i))`` over
    the active ``j``.  Distances ``d`` are along the path (``tracking="length"``) or counted in
    primitive intervals (``tracking="interval"``).  Switch costs are ``(n, n)`` arrays over
    landmark indices (default: the detection cost of the landmark switched to).  Labels are kept
    immutable so that a later improvement of ``cost(f(j))`` cannot corrupt a schedule that used the
    earlier value.
    """
    W = model.windows
    lo, hi = model._span
    lm = model._landmark_index
    det = model.detection_cost
    c = model.tracking_cost[lm].tolist()
    pos = (model.endpoints if model.tracking == "length" else np.arange(model.endpoints.size, dtype=float)).tolist()
    s1 = None if switch_cost_type1 is None else np.asarray(switch_cost_type1, dtype=float)
    s2 = None if switch_cost_type2 is None else np.asarray(switch_cost_type2, dtype=float)
    n = len(model.landmarks)
    for name, s in (("switch_cost_type1", s1), ("switch_cost_type2", s2)):
        if s is not None and (s.shape != (n, n) or not np.isfinite(s).all() or (s < 0).any()):
            raise ValueError(f"{name} must be a finite non-negative ({n}, {n}) array over landmarks")
    lmL = lm.tolist()
    detw = det[lm].tolist()
    lo_l, hi_l = lo.tolist(), hi.tolist()
    P = model.num_intervals
    inf = math.inf
    best = [inf] * W.m          # cost(f(i))
    label = [-1] * W.m          # id of the label achieving it
    lab_win: list[int] = []     # labels: window, entry endpoint, parent label
    lab_entry: list[int] = []
    lab_parent: list[int] = []

    def new_label(w, entry, parent):
        lab_win.append(w)
        lab_entry.append(entry)
        lab_parent.append(parent)
        return len(lab_win) - 1

    # events: (endpoint, 0 = start / 1 = finish, window); starts first at equal endpoints
    ev = sorted([(lo_l[w], 0, w) for w in range(W.m)] + [(hi_l[w], 1, w) for w in range(W.m)])
    active: dict[int, None] = {}
    for t, kind, i in ev:
        p = pos[t]
        if kind == 0:
            fi = pos[hi_l[i]]
            if t == 0:
                best[i], label[i] = detw[i] + c[i] * (fi - p), new_label(i, 0, -1)
            else:
                li = lmL[i]
                cand, arg = inf, -1
                for j in active:
                    if lo_l[j] >= t:
                        continue
                    sw = detw[i] if s2 is None else s2[lmL[j], li]
                    val = best[j] - c[j] * (pos[hi_l[j]] - p) + sw
                    if val < cand:
                        cand, arg = val, j
                if arg >= 0:
                    val = cand + c[i] * (fi - p)
                    if val < best[i]:
                        best[i], label[i] = val, new_label(i, t, label[arg])
            active[i] = None
        else:
            del active[i]
            if best[i] == inf or t == P:
                continue
            li = lmL[i]
            for j in active:
                sw = detw[j] if s1 is None else s1[li, lmL[j]]
                val = best[i] + sw + c[j] * (pos[hi_l[j]] - p)
                if val < best[j]:
                    best[j], label[j] = val, new_label(j, t, label[i])
    finals = [w for w in range(W.m) if hi_l[w] == P and best[w] < inf]
    if not finals:  # pragma: no cover - excluded by the coverage check
        raise RuntimeError("sweep found no schedule although the path is covered")
    w_end = min(finals, key=lambda w: best[w])
    value = best[w_end]
    tracked = np.empty((P, 1), dtype=np.int64)
    lab, stop = label[w_end], P
    while lab >= 0:
        entry = lab_entry[lab]
        tracked[entry:stop, 0] = lmL[lab_win[lab]]
        stop = entry
        lab = lab_parent[lab]
    return tracked, value


# ====================================================================== §5 combination graph
@dataclass
class CombinationResult:
    """What :func:`combination_shortest_path` found (``tracked`` None when no path exists)."""

    tracked: np.ndarray | None
    value: float
    vertices: int
    general_position: bool
    message: str


def _selections(visible: np.ndarray, k: int) -> np.ndarray:
    v = np.sort(np.asarray(visible, dtype=np.int64))
    if v.size < k:
        return np.zeros((0, k), dtype=np.int64)
    return np.array(list(itertools.combinations(v.tolist(), k)), dtype=np.int64).reshape(-1, k)


def _subset_keys(S: np.ndarray, positions: tuple, base: int) -> np.ndarray:
    key = np.zeros(S.shape[0], dtype=np.int64)
    for p in positions:
        key = key * base + S[:, p] + 1
    return key


def _count_edges(A: np.ndarray, B: np.ndarray, k: int, max_changes: int, n: int) -> int:
    if A.shape[0] == 0 or B.shape[0] == 0:
        return 0
    if max_changes >= k:
        return A.shape[0] * B.shape[0]
    base = n + 1
    ka = np.unique(A @ (base ** np.arange(k)))
    kb = B @ (base ** np.arange(k))
    same = int(np.isin(kb, ka).sum())
    if max_changes == 0:
        return same
    j = k - 1
    keysA = np.concatenate([_subset_keys(A, c, base) for c in itertools.combinations(range(k), j)])
    keysB = np.concatenate([_subset_keys(B, c, base) for c in itertools.combinations(range(k), j)])
    ua, ca = np.unique(keysA, return_counts=True)
    ub, cb = np.unique(keysB, return_counts=True)
    common, ia, ib = np.intersect1d(ua, ub, return_indices=True)
    total = int(np.sum(ca[ia] * cb[ib])) - (k - 1) * same  # S = S' shares k keys
    if max_changes == 1:
        return total
    return A.shape[0] * B.shape[0]  # pragma: no cover - counted only for max_changes in {0, 1, >= k}


def combination_shortest_path(model: LandmarkSelection, undesirability=None, weight: float = 1.0,
                              threshold: float | None = None, max_changes: int = 1, samples: int = 5,
                              time_limit: float | None = None) -> CombinationResult:
    r"""The §5 shortest path ``V_0 → V_g`` over selections of ``k`` landmarks, by dynamic programming.

    Layer ``r`` has a vertex for every ``k``-subset ``V`` of the landmarks visible over primitive
    interval ``r``.  An edge joins ``V`` (layer ``r-1``) to ``V'`` (layer ``r``) when they share at
    least ``k - max_changes`` landmarks; it costs the detection of ``V' \ V``; a vertex costs its
    tracking over its interval plus ``weight · U(V', r)``.  ``V_0`` reaches layer 0 at the detection
    cost of the whole selection; the last layer reaches ``V_g`` for free.  The layers form a DAG, so
    the shortest path is one forward pass (the paper used Moore–Bellman–d'Esopo on the same graph).
    Edges are never materialised: selections are joined on their shared sub-selections of size
    ``k - max_changes .. k`` (hash keys), which is exact because every join over-charges only
    (detection costs are non-negative) and the true intersection is among the joins.

    ``undesirability`` is None (U ≡ 0), ``"dop"`` (mean :func:`bearing_dilution_of_precision` at
    ``samples`` points of the interval; needs scene geometry), or a callable
    ``U(selections, start, end) -> array`` with ``selections`` an ``(C, k)`` array of landmark
    indices.  With ``threshold``, selections whose U exceeds it are dropped from an interval unless
    every selection there exceeds it (§5 items 1–3).
    """
    import time

    t0 = time.perf_counter()
    k, n, P = model.k, len(model.landmarks), model.num_intervals
    if not isinstance(max_changes, (int, np.integer)) or max_changes < 1:
        raise ValueError(f"max_changes must be a positive integer, got {max_changes!r}")
    max_changes = min(int(max_changes), k)
    if undesirability is not None and undesirability != "dop" and not callable(undesirability):
        raise ValueError(f"undesirability must be None, 'dop' or a callable, got {undesirability!r}")
    if undesirability == "dop" and (model.landmark_positions is None or model.path is None):
        raise ValueError("undesirability='dop' needs the scene geometry (build the model with from_scene)")
    if not np.isfinite(weight) or weight < 0:
        raise ValueError(f"undesirability_weight must be finite and non-negative, got {weight}")
    if not isinstance(samples, (int, np.integer)) or samples < 1:
        raise ValueError(f"samples must be a positive integer, got {samples!r}")
    if threshold is not None and not np.isfinite(threshold):
        raise ValueError(f"threshold must be finite, got {threshold}")
    x = model.endpoints
    det, trk = model.detection_cost, model.tracking_cost
    unit = model.interval_unit
    base = n + 1
    lo, hi = model._span
    # general position: at no interior endpoint do two windows start or end together
    ev = np.concatenate([lo[lo > 0], hi[hi < P]])
    general = bool(np.unique(ev).size == ev.size)

    def U(sel: np.ndarray, r: int) -> np.ndarray:
        if undesirability is None:
            return np.zeros(sel.shape[0])
        if undesirability == "dop":
            from .geometry.windows import path_points

            s = x[r] + (np.arange(samples) + 0.5) / samples * (x[r + 1] - x[r])
            robot = path_points(model.path, s)                              # (s, 2)
            Lm = model.landmark_positions[sel]                               # (C, k, 2)
            return bearing_dilution_of_precision(Lm[:, None], robot[None]).mean(axis=1)
        val = np.asarray(undesirability(sel, float(x[r]), float(x[r + 1])), dtype=float).reshape(-1)
        if val.shape != (sel.shape[0],) or not np.isfinite(val).all():
            raise ValueError("undesirability must return one finite value per selection")
        return val

    preds: list[np.ndarray] = []
    layers: list[np.ndarray] = []
    vertices = 2
    cost = None
    for r in range(P):
        if time_limit is not None and time.perf_counter() - t0 > time_limit:
            return CombinationResult(None, math.inf, vertices, general, "combination: time limit")
        sel = _selections(model.visible(r), k)
        u = U(sel, r)
        if threshold is not None and (u <= threshold).any():
            sel, u = sel[u <= threshold], u[u <= threshold]
        vertices += sel.shape[0]
        node = trk[sel].sum(axis=1) * unit[r] + weight * u
        dsum = det[sel].sum(axis=1)
        if r == 0:
            cost = dsum + node
            pred = np.full(sel.shape[0], -1, dtype=np.int64)
        else:
            prev = layers[-1]
            new = np.full(sel.shape[0], math.inf)
            pred = np.full(sel.shape[0], -1, dtype=np.int64)
            for j in range(k - max_changes, k + 1):
                # the cheapest previous selection containing each j-subset
                pk = np.concatenate([_subset_keys(prev, c2, base) for c2 in itertools.combinations(range(k), j)])
                pv = np.tile(cost, math.comb(k, j))
                pi = np.tile(np.arange(prev.shape[0]), math.comb(k, j))
                order = np.lexsort((pv, pk))
                pk, pv, pi = pk[order], pv[order], pi[order]
                first = np.ones(pk.size, dtype=bool)
                first[1:] = pk[1:] != pk[:-1]
                pk, pv, pi = pk[first], pv[first], pi[first]
                for comb in itertools.combinations(range(k), j):
                    keys_cur = _subset_keys(sel, comb, base)
                    kept_det = det[sel[:, list(comb)]].sum(axis=1) if j else np.zeros(sel.shape[0])
                    at = np.minimum(np.searchsorted(pk, keys_cur), max(pk.size - 1, 0))
                    hit = pk[at] == keys_cur if pk.size else np.zeros(sel.shape[0], dtype=bool)
                    val = np.where(hit, pv[at] + dsum - kept_det, math.inf)
                    better = val < new
                    new[better], pred[better] = val[better], pi[at][better]
            cost = new + node
        layers.append(sel)
        preds.append(pred)
        if not np.isfinite(cost).any():
            return CombinationResult(None, math.inf, vertices, general,
                                     f"combination: no path through interval {r} with max_changes = {max_changes}"
                                     " (two windows end or start at the same endpoint); raise max_changes")
    end = int(np.argmin(cost))
    value = float(cost[end])
    tracked = np.empty((P, k), dtype=np.int64)
    idx = end
    for r in range(P - 1, -1, -1):
        tracked[r] = layers[r][idx]
        idx = preds[r][idx]
    return CombinationResult(tracked, value, vertices, general,
                             f"combination: shortest path over {vertices} selections (max_changes = {max_changes})")


# ====================================================================== the paper's example
#: Fig. 6: landmark, x, y, detection cost, tracking cost
FIG6_LANDMARKS = (
    ("L1", 166, 188, 10.0, 1.0), ("L2", 210, 230, 8.0, 0.8), ("L3", 208, 120, 12.0, 1.2),
    ("L4", 256, 179, 14.0, 1.4), ("L5", 323, 115, 9.0, 0.9), ("L6", 321, 63, 7.0, 0.7),
    ("L7", 387, 180, 6.0, 0.6), ("L8", 410, 160, 15.0, 1.5), ("L9", 454, 74, 5.0, 0.5),
)

#: a path and four obstacles laid out like Fig. 1 (the paper does not give their coordinates): ours,
#: picked by a seeded random search among layouts for one whose optimal k = 2 schedule, like Fig. 8,
#: has 15 primitive intervals and tracks exactly L1, L2, L6, L7, L9
FIG1_PATH = ((140, 155.5), (206.8, 106.5), (281, 121.4), (360.7, 138.9), (470, 168))
FIG1_OBSTACLES = (
    ((289, 70.2), (309, 77.1), (303.9, 91.8), (283.9, 84.9)),
    ((207.6, 123.8), (239.4, 154.6), (224, 170.5), (192.2, 139.7)),
    ((444.3, 110.5), (413.2, 126.3), (401.2, 102.6), (432.2, 86.8)),
    ((357.3, 193.5), (351.6, 204.9), (331.7, 195), (337.3, 183.6)),
)


def paper_example(k: int = 2, tracking: str = "interval") -> LandmarkSelection:
    """The §7 example: the nine landmarks of Fig. 6 with their costs, a path and four obstacles laid
    out like Fig. 1 (their coordinates are not in the paper: these are ours), ``k = 2`` and the
    tracking cost incurred per primitive interval passed, as in §7.

    Examples
    --------
    >>> p = paper_example()
    >>> len(p.landmarks), p.k, p.tracking
    (9, 2, 'interval')
    """
    names = [row[0] for row in FIG6_LANDMARKS]
    Q = np.array([row[1:3] for row in FIG6_LANDMARKS], dtype=float)
    return LandmarkSelection.from_scene(np.array(FIG1_PATH, dtype=float), [list(o) for o in FIG1_OBSTACLES], Q, k,
                                        detection_cost=[row[3] for row in FIG6_LANDMARKS],
                                        tracking_cost=[row[4] for row in FIG6_LANDMARKS],
                                        tracking=tracking, names=names)
