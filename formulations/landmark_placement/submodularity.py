r"""An empirical check of the properties the lazy greedy and Wolsey's bound rely on (seed 001 §V):
monotonicity and submodularity of the robust objective :math:`F(k, \epsilon_{1:T}, \cdot)`.

Submodular: for all :math:`\mathcal A \subseteq \mathcal C \subseteq \mathcal V` and
:math:`L \in \mathcal V \setminus \mathcal C`,

.. math:: F(\mathcal A \cup \{L\}) - F(\mathcal A) \;\ge\; F(\mathcal C \cup \{L\}) - F(\mathcal C).

The paper argues it from Das & Kempe's variance-reduction results "under certain technical conditions"
and the closure of submodularity under truncation and averaging; it is not a theorem for this
objective.  :func:`submodularity_violations` draws random chains :math:`\mathcal A \subset \mathcal C`
and landmarks :math:`L` and counts the triples whose marginal gain grows (beyond a tolerance), and the
pairs where adding a landmark lowers :math:`F` (non-monotone).

Examples
--------
>>> from formulations.landmark_placement import random_trajectory_scene
>>> p = random_trajectory_scene(0, spacing=3.0)
>>> rep = submodularity_violations(p, chains=5, seed=0)
>>> rep.triples, rep.violations >= 0
(5, True)

References
----------
M. Beinhofer, J. Müller, A. Krause, W. Burgard, "Robust landmark selection for mobile robot navigation",
IROS 2013, §V (eqs. 12–14); A. Das, D. Kempe, "Algorithms for subset selection in linear regression",
STOC 2008; L. A. Wolsey, Combinatorica 2 (1982).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["SubmodularityReport", "submodularity_violations"]


@dataclass(frozen=True)
class SubmodularityReport:
    """What :func:`submodularity_violations` found.

    Attributes
    ----------
    triples : int
        ``(A, C, L)`` triples tested.
    violations : int
        Triples whose marginal gain at ``C`` exceeds the one at ``A`` by more than the tolerance.
    worst : float
        The largest excess ``gain(C) - gain(A)`` seen (<= 0 when none).
    non_monotone : int
        Additions that lowered ``F`` by more than the tolerance.
    examples : list
        Up to five violating triples ``(A, C, L, gain_A, gain_C)`` (candidate indices).
    """

    triples: int
    violations: int
    worst: float
    non_monotone: int
    examples: list = field(default_factory=list)

    @property
    def rate(self) -> float:
        """The fraction of violating triples."""
        return self.violations / self.triples if self.triples else 0.0


def submodularity_violations(problem, chains: int = 50, seed: int | None = None, tolerance: float = 1e-9,
                             max_size: int | None = None) -> SubmodularityReport:
    """Count violations of submodularity and monotonicity of ``problem``'s robust objective on random
    chains (see the module docstring).

    Parameters
    ----------
    problem : RobustLandmarkPlacement
        The model; its objective is :meth:`~formulations.RobustLandmarkPlacement.objective_function`.
    chains : int
        Triples to draw.
    seed : int, optional
        Seeds the draw.
    tolerance : float
        Gains are compared with this absolute slack (the recursion is exact to about 1e-12).
    max_size : int, optional
        Largest ``|C|`` drawn (default: a third of the candidates, at most 12).

    Returns
    -------
    SubmodularityReport
    """
    n = int(problem.num_candidates)
    if n < 2:
        raise ValueError(f"the check needs at least 2 candidates, got {n}")
    if not isinstance(chains, (int, np.integer)) or isinstance(chains, bool) or chains < 1:
        raise ValueError(f"chains must be a positive integer, got {chains!r}")
    top = max(1, min(n - 1, 12 if max_size is None else int(max_size), max(1, n // 3)))
    rng = np.random.default_rng(seed)
    F = problem.objective_function()
    violations, non_monotone, worst, examples = 0, 0, -np.inf, []
    for _ in range(int(chains)):
        size_c = int(rng.integers(1, top + 1))
        perm = rng.permutation(n)
        C = sorted(perm[:size_c].tolist())
        size_a = int(rng.integers(0, size_c + 1))
        A = sorted(rng.choice(C, size=size_a, replace=False).tolist()) if size_a else []
        L = int(perm[size_c])
        fa, fc = F.value(A), F.value(C)
        fal, fcl = F.value(sorted(A + [L])), F.value(sorted(C + [L]))
        gain_a, gain_c = fal - fa, fcl - fc
        non_monotone += int(gain_a < -tolerance) + int(gain_c < -tolerance) + int(fc < fa - tolerance)
        excess = gain_c - gain_a
        worst = max(worst, excess)
        if excess > tolerance:
            violations += 1
            if len(examples) < 5:
                examples.append((A, C, L, float(gain_a), float(gain_c)))
    return SubmodularityReport(int(chains), violations, float(worst), non_monotone, examples)
