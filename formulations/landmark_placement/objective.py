"""The truncated, k-averaged robust objective of eqs. (7)–(12) with a cache of covariance recursions."""

from __future__ import annotations

import numpy as np

from .solution import TOLERANCE, robust_subsets


class RobustObjective:
    r"""The truncated, k-averaged objective of eqs. (7)–(12) with a cache of covariance recursions.

    :math:`g(\mathcal S) = \frac1T\sum_t \min(tr\,\hat S^\varnothing_t - tr\,\hat S^{\mathcal S}_t,\ tr\,\hat S^\varnothing_t - \epsilon_t)`
    (eqs. 7, 8, 10) and :math:`F(k, \epsilon, \mathcal A)` = mean of :math:`g(\mathcal A \setminus \mathcal B)`
    over :math:`|\mathcal B| \le k` (eq. 9).  Counts objective (set) evaluations and covariance recursions.
    """

    def __init__(self, model):
        self.model = model
        self.eps = model.epsilon
        self.cache: dict[tuple, tuple[float, float, int]] = {}
        self.set_evaluations = 0
        self.trace_evaluations = 0
        empty = model.traces([()])[:, 0]
        self.trace_evaluations += 1
        self.empty_trace = empty
        self.cap = empty - self.eps
        self.c = float(self.cap.mean())  # eq. 11

    def evaluate(self, subsets) -> None:
        todo = [s for s in {tuple(sorted(s)) for s in subsets} if s not in self.cache]
        step = 2048
        for i in range(0, len(todo), step):
            part = todo[i:i + step]
            tr = self.model.traces(part)
            self.trace_evaluations += len(part)
            g = np.minimum(self.empty_trace[:, None] - tr, self.cap[:, None]).mean(axis=0)
            gap = tr - self.eps[:, None]
            worst_t = np.argmax(gap, axis=0)
            for b, s in enumerate(part):
                self.cache[s] = (float(g[b]), float(gap[worst_t[b], b]), int(worst_t[b]))

    def value(self, A) -> float:
        subs = robust_subsets(A, self.model.k)
        self.evaluate(subs)
        self.set_evaluations += 1
        return float(np.mean([self.cache[s][0] for s in subs]))

    def values_with(self, A, candidates) -> np.ndarray:
        """:math:`F(k, \\epsilon, \\mathcal A \\cup \\{L\\})` for each candidate ``L`` (batched)."""
        subs = {L: robust_subsets(list(A) + [L], self.model.k) for L in candidates}
        self.evaluate([s for v in subs.values() for s in v])
        self.set_evaluations += len(candidates)
        return np.array([np.mean([self.cache[s][0] for s in subs[L]]) for L in candidates])

    def feasible(self, A) -> bool:
        subs = robust_subsets(A, self.model.k)
        self.evaluate(subs)
        return all(self.cache[s][1] <= TOLERANCE for s in subs)

    def worst(self, A):
        subs = robust_subsets(A, self.model.k)
        self.evaluate(subs)
        b = max(subs, key=lambda s: self.cache[s][1])
        return self.cache[b][1], b, self.cache[b][2]

    def known_violating_subset(self, A) -> bool:
        """True when some cached :math:`\\mathcal A \\setminus \\mathcal B` (``|B| <= k``) is known to violate."""
        for s in robust_subsets(A, self.model.k):
            hit = self.cache.get(s)
            if hit is not None and hit[1] > TOLERANCE:
                return True
        return False
