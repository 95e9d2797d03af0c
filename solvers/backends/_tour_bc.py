"""The sparse branch-and-cut of ``"highs-bc"`` (``search="cut"``, the default): root cutting planes on a
candidate edge set with pricing over the whole matrix, reduced-cost fixing against the LKH incumbent,
then a best-first branch-and-cut with strong branching on the same warm-started HiGHS LP; not a
back-end itself.

Separation, in order, each round: violated cuts of the pool; subtour cuts of tour segments
(:func:`solvers.tours.combs.segment_cuts`) and of the support's components; exact subtour cuts by
minimum cut (Stoer–Wagner on the support with its ``x_e = 1`` paths shrunk,
:func:`solvers.tours.violated_subtours`); then blossoms (Padberg–Hong's odd components and
Grötschel–Holland's thresholds), combs with tight-set teeth (:func:`solvers.tours.combs.violated_combs`)
and the combs of the support with its tight sets shrunk (:func:`solvers.tours.shrink.shrunk_combs`: the
blossoms of the shrunk graph, exactly at the root); when a round has found few cuts, the pool's nearly
tight cuts tightened (:func:`solvers.tours.tighten.tighten`); when all those find nothing, the exact
blossom separation of Padberg–Rao in Letchford–Reinelt–Theis's form
(:func:`solvers.tours.blossoms.exact_blossoms`, a Gomory–Hu tree of the support).  At the root, when
those find nothing or the bound tails off, local cuts (``LOCAL_CUTS``; :mod:`solvers.tours.local_cuts`):
facets of the graphical TSP of a shrunk graph of about 11 nodes, found by an exact oracle.
Branching fixes an edge; with ``SUBTOUR_BRANCHING`` (off by default) a segment S of the incumbent tour
with x(delta(S)) near 3 may be branched on instead, x(delta(S)) = 2 against x(delta(S)) >= 4, whichever
strong branching scores higher (the row of S's subtour constraint, pinned in the LP, gets the child's
bounds).  Every family used is counted in ``Result.metrics["cut_families"]``; the bound is an LP optimum over
*all* edges (no negative reduced cost left) or, when the run stops early, the Lagrangian bound of the
last duals, valid over all edges (``Result.metrics["bound_kind"]``).

References
----------
.. [1] Applegate, Bixby, Chvátal, Cook (2006), *The Traveling Salesman Problem: A Computational Study*,
   Princeton UP (core LP and pricing ch. 12, local cuts ch. 10, strong branching ch. 14).
.. [2] Padberg, Rinaldi (1991), SIAM Review 33(1), 60–100.
.. [3] Padberg, Rinaldi (1990), Math. Programming 47, 219–257 (combs from blossoms of a shrunk graph).
"""

from __future__ import annotations

import heapq
import time

import numpy as np

from ..tours import tour_from_edges, violated_blossoms, violated_blossoms_by_threshold, violated_subtours
from ..tours.blossoms import exact_blossoms
from ..tours.combs import segment_cuts, segment_handles, segment_values, tooth_candidates, violated_combs
from ..tours.local_cuts import local_cuts, set_form
from ..tours.shrink import path_shrinking, shrunk_combs, tight_shrinking
from ..tours.tighten import support_matrix, tighten
from ._shared import bound_changes, column_branch_scores, strong_branch, strong_branch_scores
from ._tour_cuts import mip_search
from ._tour_lp import CutLP, SetCut, cut_coefficients

#: exact blossom separation at tree nodes too (it always runs at the root).  Off: on gr229 / pr299 /
#: rd400 / si175 at 60 s (load ~4.7) root-only proved 3 of 4 (rd400 0.079 %), every node 1 of 4, none 2 of 4.
TREE_EXACT = False

#: local cuts at tree nodes (an experiment, off at 0): rounds per node where the other families find nothing or
#: the bound tails off, each node's rounds for at most ``TREE_LOCAL_SECONDS`` in all; the cuts are global rows like
#: any other.  1 round of 0.5 s, 600 s (session 17, load 2): d493 open at 34999 (34997 without), fl417 at 11855
#: (11854-11856 without): not enough to prove either, so off.
TREE_LOCAL_ROUNDS = 0
TREE_LOCAL_SECONDS = 1.0

#: integer lengths: a node is pruned, an edge fixed out, a bound rounded up only when the LP value exceeds
#: ``incumbent - 1`` (the next integer) by this much; HiGHS's LP values carry its feasibility tolerances.
#: (Set after d657 was closed at its incumbent 48913 with 1e-6; TSPLIB's 48912 turned out to be the optimum
#: of d657 with single-precision coordinates, not of this double-precision matrix: tsp.md, session 12.)
PROOF_EPS = 1e-3

#: combs from the blossoms of the support with tight sets shrunk (:func:`solvers.tours.shrink.shrunk_combs`),
#: every round after the comb heuristics; Padberg–Rao's exact separation on the shrunk graph only where the
#: exact blossoms run (the root).  Root gaps at the root's tailing-off (one run each, load ~2, tightening off):
#: pr299 0.337 -> 0.161 %, rd400 0.256 -> 0.237 %, att532 0.286 -> 0.189 %, d493 0.189 -> 0.121 %, lin318
#: 0.069 -> 0.067 %, pcb442 0.096 -> 0.102 % (benchmarks/results/tsp.md).
SHRUNK_COMBS = True

#: when a round has found fewer than this many cuts, the pool's nearly tight cuts (slack < 0.2, at most
#: 50) are tightened (:func:`solvers.tours.tighten.tighten`: single-node moves within the atom pattern);
#: 0 turns it off.  pr299 at 60 s (load ~3): proven in 49.0 s with it, open (48186) without.
TIGHTEN = 10

#: the root cut loop's tailing-off test: stop when the bound rose by less than ``ROOT_TAIL_EPS``
#: (relative) over ``ROOT_TAIL_ROUNDS`` rounds.  Tried and not kept (benchmarks/results/tsp.md, "root
#: experiment"): 30 rounds at 1e-6 (every family exhausted; d493's root 88 s at a 0.10 % gap instead of 1.1 s at
#: 0.23 %) ended d493 / d657 / gr666 at 600 s with lower bounds than this setting (34979 / 48849 /
#: 294238 against 34986 / 48862 / 294321) and made the n <= 400 proofs slower (si175 38 s, pr299 49 s
#: against 13 s, 27 s).
ROOT_TAIL_ROUNDS = 6
ROOT_TAIL_EPS = 1e-5

#: branching on subtour sets beside edges (ABCC ch. 14): for the ``SUBTOUR_CANDIDATES`` segments S of the
#: incumbent tour with x(delta(S)) nearest 3, the children x(delta(S)) = 2 and x(delta(S)) >= 4 are scored by
#: the same strong branching as the edges, and the best of both kinds is taken.  Off: an experiment
#: (benchmarks/results/tsp.md), not what the tables ran.
SUBTOUR_BRANCHING = False
SUBTOUR_CANDIDATES = 4

#: two-stage strong branching (an experiment, off when ``STRONG_STAGE2`` is empty): the
#: ``STRONG_STAGE1 = (candidates, iterations)`` most fractional columns are scored with that many dual
#: simplex iterations per child, then the ``STRONG_STAGE2 = (candidates, iterations)`` best of them again;
#: off, the 6 most fractional columns get 60 iterations each (ABCC 2006, ch. 14 score their candidates in
#: stages the same way)
STRONG_STAGE1 = (24, 20)
STRONG_STAGE2: tuple = ()


#: local cuts (:mod:`solvers.tours.local_cuts`) at the root: seeds tried per round, when the other families
#: find nothing or the bound tails off, at most ``LOCAL_CUTS_ROUNDS`` rounds per root cut loop; 0: off.
#: ``LOCAL_CUTS_SIZE`` classes per shrunk graph (a tuple: sizes tried in turn, a larger one only when the
#: smaller found nothing, with ``LOCAL_CUTS_LARGE_TRIES`` seeds, and only on ``LOCAL_CUTS_LARGE_MIN_N`` nodes
#: or more; above 13 classes the oracle is an exact TSP, :class:`solvers.tours.local_cuts.TourOracle`),
#: ``LOCAL_CUTS_SHRINK`` the shrinking of its nodes.  ``(11, 20)`` is an experiment, off (session 14,
#: benchmarks/results/tsp.md): d657 proven in 581 s (open at 48897 with 11 alone), but pr439 423 s instead
#: of 167 s, gr431 172 s instead of 70 s; on n <= 400 it cost 5-16 s per instance.
LOCAL_CUTS = 30
LOCAL_CUTS_ROUNDS = 40
LOCAL_CUTS_SHARE = 0.25  # of the time left when the root begins, at most, for the local cut separation
LOCAL_CUTS_SIZE: int | tuple = 11
LOCAL_CUTS_LARGE_MIN_N = 401
LOCAL_CUTS_LARGE_TRIES = 30
LOCAL_CUTS_SHRINK = "path"


def candidate_pairs(C, k, tours):
    """The ``k`` nearest neighbours of every node in the matrix ``C`` (no coordinates needed) and the
    edges of ``tours``."""
    N = C.shape[0]
    k = min(k, N - 1)
    D = C.copy()
    np.fill_diagonal(D, np.inf)
    nn = np.argpartition(D, k - 1, axis=1)[:, :k]
    pairs = [np.column_stack([np.repeat(np.arange(N), k), nn.ravel()])]
    for t in tours:
        t = np.asarray(t)
        pairs.append(np.column_stack([t, np.roll(t, -1)]))
    return np.concatenate(pairs)


def separate(lp: CutLP, x, order, combs=True, tol=1e-6, handles=400, exact=True):
    """Violated cuts at ``x`` (see the module doc), cheapest families first; ``exact`` adds the exact
    blossom separation when the heuristics find nothing."""
    N, u, v = lp.N, lp.u, lp.v
    cuts = lp.violated_in_pool(x)
    if cuts:
        return cuts
    seg = segment_values(order, u, v, x) if order is not None else None
    if order is not None:
        cuts = [SetCut(s, r, "subtour-segment") for s, r in segment_cuts(order, u, v, x, tol, seg=seg)]
    sub = violated_subtours(N, u, v, x, tol)
    cuts += [SetCut([np.flatnonzero(m)], m.sum() - 1, "subtour") for m in sub]
    if cuts:
        return cuts
    seen = set()
    for H, teeth, rhs in violated_blossoms(N, u, v, x, tol) + violated_blossoms_by_threshold(N, u, v, x, tol):
        c = SetCut([np.flatnonzero(H)] + [np.array([u[e], v[e]]) for e in teeth], rhs, "blossom")
        if c.key not in seen:
            seen.add(c.key)
            cuts.append(c)
    if combs:
        T, val = tooth_candidates(N, u, v, x, order, seg=seg)
        H = segment_handles(order, u, v, x, limit=handles, seg=seg) if order is not None else ()
        for sets, rhs in violated_combs(N, u, v, x, T, val, tol, handles=H):
            c = SetCut(sets, rhs, "comb")
            if c.key not in seen:
                seen.add(c.key)
                cuts.append(c)
    if combs and SHRUNK_COMBS:
        labellings = [path_shrinking(N, u, v, x, tol), tight_shrinking(N, u, v, x, tol)]
        for sets, rhs in shrunk_combs(N, u, v, x, labellings, tol, exact=exact):
            c = SetCut(sets, rhs, "comb-shrunk")
            if c.key not in seen:
                seen.add(c.key)
                cuts.append(c)
    if TIGHTEN and len(cuts) < TIGHTEN:
        W = support_matrix(N, u, v, x)
        for c in lp.nearly_tight(x):
            if not c.unit:
                continue
            got = tighten(c.sets, c.rhs, W, tol)
            if got is not None:
                t = SetCut(got[0], got[1], "tighten")
                if t.key not in seen:
                    seen.add(t.key)
                    cuts.append(t)
    if not cuts and exact:
        for H, teeth, rhs in exact_blossoms(N, u, v, x, tol):
            cuts.append(SetCut([np.flatnonzero(H)] + [np.array([u[e], v[e]]) for e in teeth], rhs, "blossom-exact"))
    return cuts


def separate_local(lp: CutLP, x, order, seconds=None, tol=1e-6):
    """Violated local cuts at ``x`` (:func:`solvers.tours.local_cuts.local_cuts`, ``LOCAL_CUTS`` seeds) as
    weighted set rows, the separation stopped after ``seconds``."""
    deadline = None if seconds is None else time.perf_counter() + seconds
    out = []
    sizes = (LOCAL_CUTS_SIZE,) if np.isscalar(LOCAL_CUTS_SIZE) else tuple(LOCAL_CUTS_SIZE)
    if lp.N < LOCAL_CUTS_LARGE_MIN_N:
        sizes = sizes[:1]
    for i, size in enumerate(sizes):  # a larger shrunk graph only when the smaller ones found nothing
        tries = LOCAL_CUTS if i == 0 else LOCAL_CUTS_LARGE_TRIES
        for classes, a, b in local_cuts(lp.N, lp.u, lp.v, x, order, size=int(size), tries=tries, tol=tol,
                                        shrink=LOCAL_CUTS_SHRINK or None, deadline=deadline):
            sets, w, r = set_form(classes, a, b)
            out.append(SetCut(sets, r, "local", weights=w))
        if out:
            break
    return out


def cut_loop(lp: CutLP, remaining, order, cutoff=np.inf, max_rounds=200, tail_rounds=6, tail_eps=1e-5,
             combs=True, handles=400, exact=True, local_rounds=0, local_seconds=None, proven=None):
    """Separate and re-solve until no cut is found or the bound tails off; ``(state, x, obj)``, state
    ``"ok"``, ``"pruned"``, ``"infeasible"``, ``"time"`` or ``"error"`` (an LP that failed twice,
    :meth:`CutLP.run`; ``lp.status()`` names HiGHS's status).  Where the other families find nothing or the
    bound tails off, up to ``local_rounds`` rounds of local cuts (:func:`separate_local`) go on, for at
    most ``local_seconds`` in all, and not once ``proven(obj)`` says the LP's value already proves the
    incumbent (before pricing)."""
    hist = []
    local_end = None if local_seconds is None else time.perf_counter() + local_seconds
    x = obj = None
    for r in range(max_rounds):
        if not lp.run(remaining()):
            return "time", x, obj
        st = lp.status()
        if st == "infeasible":
            return "infeasible", None, None
        if st != "optimal":  # "time", or an LP that failed twice (CutLP.run): the caller stops with it
            return "time" if st == "time" else "error", x, obj
        x, obj = lp.x(), lp.objective()
        if obj >= cutoff:
            return "pruned", x, obj
        hist.append(obj)
        tailed = len(hist) > tail_rounds and hist[-1] - hist[-1 - tail_rounds] < tail_eps * max(1.0, abs(obj))
        cuts = [] if tailed else separate(lp, x, order, combs, handles=handles, exact=exact)
        if (not cuts and local_rounds > 0 and not (proven is not None and proven(obj))
                and (local_end is None or time.perf_counter() < local_end)):
            local_rounds -= 1
            left = [t for t in (remaining(), None if local_end is None else local_end - time.perf_counter())
                    if t is not None]
            cuts = separate_local(lp, x, order, min(left) if left else None)
            if cuts:
                hist = hist[-1:]
        if not cuts:
            return "ok", x, obj
        lp.add_cuts(cuts)
        if r % 5 == 4:
            lp.purge()
    return "ok", x, obj


def choose_branch(lp: CutLP, x, candidates=6, iterations=60, with_score=False):
    """The fractional column to branch on: strong branching (:func:`solvers.backends._shared.strong_branch`)
    among the ``candidates`` most fractional ones, or in two stages when ``STRONG_STAGE2`` is set (the
    first stage's best get the second's iterations); ``None`` when ``x`` is integral."""
    frac = np.abs(x - np.round(x))
    cand = np.flatnonzero(frac > 1e-6)
    if cand.size == 0:
        return None
    if STRONG_STAGE2:
        cand = cand[np.argsort(-frac[cand], kind="stable")][:STRONG_STAGE1[0]]
        scores = column_branch_scores(lp.h, cand, STRONG_STAGE1[1])
        cand = cand[np.argsort(-scores, kind="stable")][:STRONG_STAGE2[0]]
        iterations = STRONG_STAGE2[1]
    else:
        cand = cand[np.argsort(-frac[cand], kind="stable")][:candidates]
    if with_score:
        j, score = strong_branch(lp.h, cand.tolist(), cand, iterations, with_score=True)
        return int(j), score
    return int(strong_branch(lp.h, cand.tolist(), cand, iterations))


def subtour_candidates(lp: CutLP, x, order, count=SUBTOUR_CANDIDATES):
    """Node sets for subtour branching: the segments of ``order`` (3 to n/2 nodes) whose
    x(delta(S)) is nearest 3, at most ``count``, none with x(delta(S)) outside (2.2, 3.8)."""
    if order is None or count <= 0:
        return []
    s, L, c = segment_values(order, lp.u, lp.v, x)
    ok = np.flatnonzero((L >= 3) & (c > 2.2) & (c < 3.8))
    ok = ok[np.argsort(np.abs(c[ok] - 3.0), kind="stable")][:count]
    order = np.asarray(order)
    return [np.sort(order[s[k]: s[k] + L[k]]) for k in ok.tolist()]


def _branch_row_bounds(lp: CutLP, cut, side) -> None:
    """The row of the subtour constraint ``cut`` of S bounded for a subtour branching child: ``side`` 2 is
    x(delta(S)) = 2, 4 is x(delta(S)) >= 4, None the constraint itself (x(delta(S)) >= 2)."""
    m = cut.rhs + 1  # |S|
    if side is None:
        lp.set_row_bounds(cut, -np.inf, m - 1)
    elif side == 2:
        lp.set_row_bounds(cut, m - 1, m - 1)
    else:
        lp.set_row_bounds(cut, -np.inf, m - 2)


def subtour_branch(lp: CutLP, x, order, active=(), iterations=60):
    """``(cut, score)``: the best subtour set to branch on by strong branching (the row of its subtour
    constraint, added to the LP and pinned, bounded to x(delta(S)) = 2 and to >= 4 in turn), or
    ``(None, -inf)``.  Sets whose rows are branched on at this node (cut keys ``active``) are skipped."""
    rows, was_pinned = [], []
    for S in subtour_candidates(lp, x, order):
        c = SetCut([S], S.size - 1, "subtour")
        if c.key in active:
            continue
        lp.add_cuts([c])
        c = lp.pool[c.key]
        was_pinned.append(c.pinned)
        c.pinned = True
        rows.append(c)
    if not rows:
        return None, -np.inf
    lp.run(None)  # the new rows are slack: the same optimum, a basis with them
    scores = strong_branch_scores(lp.h, len(rows), lambda k, side: _branch_row_bounds(lp, rows[k], side), (2, 4),
                                  iterations)
    k = int(np.argmax(scores))
    for i, (c, p) in enumerate(zip(rows, was_pinned)):
        if i != k:
            c.pinned = p  # the others may leave the LP again (purge)
    return rows[k], float(scores[k])


def _set_branch_rows(lp: CutLP, current: dict, want: dict) -> None:
    """Move the subtour branching rows from the node ``current`` (cut key -> 2 or 4) to ``want``."""
    for key in set(current) | set(want):
        _branch_row_bounds(lp, lp.pool[key], want.get(key))


def is_tour_x(lp: CutLP, x):
    sel = x > 0.5
    if np.abs(x - np.round(x)).max() > 1e-6:
        return None
    return tour_from_edges(lp.N, lp.u[sel], lp.v[sel])


def branch_and_cut(lp: CutLP, remaining, order, integral, ub, ub_x, root_lb, stats, max_nodes=10 ** 9):
    """Best-first branch-and-cut (branching fixes an edge to 0 or 1; cuts are global rows).

    Returns ``(ub, ub_x, bound, closed)``: the best tour value and its edge vector over the LP
    columns (``ub_x`` may be ``None`` when the incumbent lies outside the final columns), the proven
    lower bound, and whether the tree was closed."""
    lp_ = lp.h.getLp()
    base_lo = np.asarray(lp_.col_lower_, dtype=float).copy()
    base_hi = np.asarray(lp_.col_upper_, dtype=float).copy()

    def cutoff():
        return ub - 1 + PROOF_EPS if integral else ub - 1e-9 * max(1.0, abs(ub))

    heap = [(root_lb, 0, ())]
    counter = 1
    current: dict = {}
    current_rows: dict = {}  # subtour branching rows of the node: cut key -> 2 or 4
    nodes = 0
    while heap:
        node_lb, _, fixes = heapq.heappop(heap)
        if node_lb >= cutoff():
            continue
        rem = remaining()
        if (rem is not None and rem <= 0) or nodes >= max_nodes:
            heapq.heappush(heap, (node_lb, 0, fixes))
            break
        nodes += 1
        want = {j: val for j, val in fixes if not isinstance(j, tuple)}
        want_rows = {j[1]: val for j, val in fixes if isinstance(j, tuple)}
        idx, lo, hi = bound_changes(current, want, base_lo, base_hi)
        if idx.size:
            lp.h.changeColsBounds(idx.size, idx.astype(np.int32), lo, hi)
        if current_rows or want_rows:
            _set_branch_rows(lp, current_rows, want_rows)
        current, current_rows = want, want_rows
        state, x, obj = cut_loop(lp, remaining, order, cutoff(), max_rounds=30, tail_rounds=3, tail_eps=1e-5,
                                   handles=100, exact=TREE_EXACT, local_rounds=TREE_LOCAL_ROUNDS,
                                   local_seconds=TREE_LOCAL_SECONDS if TREE_LOCAL_ROUNDS else None)
        if state in ("time", "error"):  # the node stays open: its bound is still valid
            heapq.heappush(heap, (node_lb, 0, fixes))
            if state == "error":
                stats["stop_reason"] = f"HiGHS returned {lp.status()!r} on the LP of node {nodes}"
            break
        if state == "infeasible":
            continue
        if not current_rows:  # the safe bound (CutLP.column_bound; branching rows change the rows' rhs)
            lo, hi = base_lo.copy(), base_hi.copy()
            for j, val in want.items():
                lo[j] = hi[j] = val
            safe = lp.column_bound(lo, hi)
            if safe >= cutoff():
                continue
            if state == "pruned":  # the LP's value said prune, the Lagrangian bound does not: branch on
                stats["unsafe_prunes"] = stats.get("unsafe_prunes", 0) + 1
            obj = min(obj, safe)
        elif state == "pruned":
            continue
        t = is_tour_x(lp, x)
        if t is not None:
            if obj < ub - 1e-9:
                ub, ub_x = float(lp.cost @ np.round(x)), np.round(x)
            continue
        got = choose_branch(lp, x, with_score=True)
        if got is None:  # integral with subtours (the cut loop tailed off first): cut them off, solve again
            lp.add_cuts(separate(lp, x, order))
            heapq.heappush(heap, (max(obj, node_lb), counter, fixes))
            counter += 1
            continue
        j, score = got
        children = [((j, 1.0),), ((j, 0.0),)]
        if SUBTOUR_BRANCHING:
            cut, s_score = subtour_branch(lp, x, order, active=current_rows)
            if cut is not None and s_score > score:
                children = [((("S", cut.key), 2),), ((("S", cut.key), 4),)]
                stats["subtour_branches"] = stats.get("subtour_branches", 0) + 1
        for extra in children:
            heapq.heappush(heap, (max(obj, node_lb), counter, fixes + extra))
            counter += 1
    stats["nodes"] = nodes
    if current:  # back to the root bounds
        idx = np.array(sorted(current), dtype=np.int32)
        lp.h.changeColsBounds(idx.size, idx, base_lo[idx], base_hi[idx])
    if current_rows:
        _set_branch_rows(lp, current_rows, {})
    open_lbs = [n[0] for n in heap if n[0] < cutoff()]
    if not open_lbs:
        return ub, ub_x, ub, True
    return ub, ub_x, min(open_lbs), False


def sparse_branch_and_cut(C, fixed_pairs, integral, ub_order, remaining, threads, seed, options, k_nearest=10,
                          extra_tours=(), tree="own"):
    """Root, fixing and search on the ``N x N`` symmetric cost matrix ``C`` (``inf``: no edge).

    Returns ``(status, order_or_None, bound, metrics)`` with status ``"optimal"``, ``"time"``,
    ``"infeasible"`` or ``"error"`` (the search stopped before the time limit, ``metrics["stop_reason"]``
    says why; the bound holds); ``order`` is a closed order on ``0..N-1`` (the incumbent when nothing better was
    found)."""
    t0 = time.perf_counter()
    N = C.shape[0]
    tours = [t for t in [ub_order, *extra_tours] if t is not None]
    lp = CutLP(C, candidate_pairs(C, k_nearest, tours), fixed_pairs, threads, seed, options)
    ub = float(C[ub_order, np.roll(ub_order, -1)].sum()) if ub_order is not None else np.inf
    metrics = {"candidate_edges": int(lp.u.size), "edges_total": int(N * (N - 1) // 2)}
    trivial = 0.0
    bound, kind = trivial, "none"

    def rounded(b):
        return float(np.ceil(b - PROOF_EPS)) if integral else float(b)

    def proves(b):
        return np.isfinite(ub) and (rounded(b) >= ub - 1e-6 if integral else b >= ub - 1e-9 * max(1.0, abs(ub)))

    def finish(status, b, k, order=None):
        metrics.update(cut_families=lp.family_counts(), lp_rows=len(lp.cuts), lp_columns=int(lp.u.size),
                       bound_kind=k, seconds_root=metrics.get("seconds_root", time.perf_counter() - t0))
        if lp.retries:
            metrics["lp_retries"] = lp.retries  # LPs solved again from scratch (CutLP.run)
        return status, order if order is not None else ub_order, b, metrics

    # -- root: cut, price, repeat
    priced_out = False
    rem = remaining()
    local_end = None if rem is None else time.perf_counter() + LOCAL_CUTS_SHARE * rem
    for _ in range(50):
        left = None if local_end is None else max(0.0, local_end - time.perf_counter())
        state, x, obj = cut_loop(lp, remaining, ub_order, tail_rounds=ROOT_TAIL_ROUNDS, tail_eps=ROOT_TAIL_EPS,
                                 max_rounds=max(200, 20 * ROOT_TAIL_ROUNDS),
                                 local_rounds=LOCAL_CUTS_ROUNDS if LOCAL_CUTS else 0, local_seconds=left,
                                 proven=proves)  # no local cuts once the LP's value proves the incumbent
        if state == "infeasible":
            # on a column subset infeasibility is not final: price with the phase-1 duals is not done here
            added = lp.add_edges(np.column_stack(np.triu_indices(N, 1)))
            if added:
                continue
            return finish("infeasible", None, "infeasible")
        if state == "error":
            metrics["stop_reason"] = f"HiGHS returned {lp.status()!r} on the root LP"
        if state in ("time", "error"):
            if x is not None:
                try:
                    bound, kind = max(bound, lp.lagrangian_bound()), "lagrangian"
                except Exception:  # pragma: no cover - no duals
                    pass
            return finish(state, rounded(bound) if kind != "none" else None, kind)
        R = lp.full_reduced_costs()
        last = lp.lagrangian_bound(R)  # at the duals that reduced-cost fixing below uses
        bound, kind = max(bound, last), "lagrangian"
        if lp.price(R) == 0:  # the bound stays the Lagrangian one, equal to the LP's value up to tolerances
            priced_out = True
            kind = "lp-all-edges"
            break
    metrics["root_bound"] = float(bound)
    metrics["seconds_root"] = time.perf_counter() - t0
    if not priced_out:
        rem = remaining()
        if rem is None or rem > 0:
            metrics["stop_reason"] = "pricing added edges in each of 50 rounds"
            return finish("error", rounded(bound), kind)
        return finish("time", rounded(bound), kind)
    if proves(bound):
        return finish("optimal", ub, kind)
    # -- reduced-cost fixing over all edges against the incumbent
    R = lp.full_reduced_costs()
    out = np.zeros(0, dtype=np.int64)
    slack = (ub - 1 - last + PROOF_EPS) if integral else (ub - last + 1e-9 * max(1.0, abs(ub)))
    if np.isfinite(ub):
        iu = np.triu_indices(N, 1)
        keep = R[iu] <= slack
        lp.add_edges(np.column_stack([iu[0][keep], iu[1][keep]]))
        Rl = R[lp.u, lp.v]
        is_fixed = np.zeros(lp.u.size, dtype=bool)
        fx = {tuple(e) for e in lp.fixed_pairs}
        for k, (a, b) in enumerate(zip(lp.u.tolist(), lp.v.tolist())):
            if (a, b) in fx:
                is_fixed[k] = True
        out = np.flatnonzero((Rl > slack) & ~is_fixed)
        lp.fix_out(out)
        metrics["edges_fixed_out"] = int(metrics["edges_total"] - keep.sum())  # deleted or bounded at 0
        metrics["edges_bounded_at_0"] = int(out.size)
        metrics["search_edges"] = int(lp.u.size - out.size)
    # -- search
    if tree == "mip":
        return _mip_tree(lp, obj, ub, ub_order, integral, remaining, threads, seed, options, metrics, finish, rounded,
                         bound, out)
    stats: dict = {}
    ub2, ub_x, b, closed = branch_and_cut(lp, remaining, ub_order, integral, ub, None, bound, stats)
    metrics["nodes"] = stats.get("nodes", 0)
    if stats.get("unsafe_prunes"):
        metrics["unsafe_prunes"] = stats["unsafe_prunes"]
    if stats.get("subtour_branches"):
        metrics["subtour_branches"] = stats["subtour_branches"]
    if stats.get("stop_reason"):
        metrics["stop_reason"] = stats["stop_reason"]
    order = ub_order
    if ub_x is not None and ub2 < ub - 1e-9:
        sel = ub_x > 0.5
        order = tour_from_edges(N, lp.u[sel], lp.v[sel])
        ub = ub2
    if closed:
        return finish("optimal", ub, "branch-and-cut tree closed", order)
    return finish("error" if "stop_reason" in metrics else "time", rounded(max(bound, b)), "branch-and-cut open nodes",
                  order)


def _mip_tree(lp, obj, ub, ub_order, integral, remaining, threads, seed, options, metrics, finish, rounded, bound,
              out):
    """``tree="mip"``: HiGHS's MIP on the columns left by reduced-cost fixing, with the root cuts tight at
    the root LP (:func:`solvers.backends._tour_cuts.mip_search`)."""
    N = lp.N
    u, v, cost = lp.u, lp.v, lp.cost
    fixed = np.zeros(u.size, dtype=bool)
    fx = {tuple(e) for e in lp.fixed_pairs}
    for k, (a, b) in enumerate(zip(u.tolist(), v.tolist())):
        fixed[k] = (a, b) in fx
    drop = np.zeros(u.size, dtype=bool)
    drop[out] = True
    ub_x = None
    if ub_order is not None:
        t = np.asarray(ub_order)
        ub_x = np.zeros(u.size)
        ub_x[lp.col[t, np.roll(t, -1)]] = 1.0
    pool = [(cut_coefficients(lp.cuts, N, u, v), np.array([c.rhs for c in lp.cuts]))] if lp.cuts else []
    got = {}

    def result(status, x_best, lb, msg):
        got.update(status=status, x=x_best, lb=lb, msg=msg)
        return None

    mip_search(lp.h, N, u, v, cost, fixed, integral, ub_x, obj, drop, pool, threads, seed, options, remaining,
               True, result, "")
    metrics["mip"] = got.get("msg", "")
    x = got.get("x")
    order = ub_order
    if x is not None:
        sel = x > 0.5
        order = tour_from_edges(N, u[sel], v[sel]) or ub_order
    value = float(C_len(lp, order))
    if got.get("status") is not None and got["status"].name == "OPTIMAL":
        return finish("optimal", value, "MIP closed", order)
    lb = got.get("lb")
    return finish("time", rounded(max(bound, lb if lb is not None else bound)), "MIP open", order)


def C_len(lp, order):
    t = np.asarray(order)
    return lp.C[t, np.roll(t, -1)].sum()
