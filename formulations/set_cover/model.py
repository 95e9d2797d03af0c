r"""Set-cover landmark placement: every demand point must see at least r landmarks.

The coverage form of landmark placement from the related work of Beinhofer et al. (§II: Sala et al.
cover an environment so that every position sees at least :math:`n \ge 1` landmarks).  With
candidate locations :math:`j` of cost :math:`c_j`, demand points :math:`i` (trajectory samples) and
the sets :math:`S_i` of candidates that cover point :math:`i`, the set *multicover* problem is

.. math::

    \min \sum_j c_j x_j \quad\text{s.t.}\quad \sum_{j \in S_i} x_j \ge r_i \;\; \forall i,
    \qquad x_j \in \{0, 1\}.

:math:`r_i = k + 1` makes the cover robust to any :math:`k` missing landmarks.  The same model reads
the OR-Library set-cover benchmarks (:func:`instances.orlib.read_orlib_scp`), on which the MILP
reaches the proven optima and the greedy's gap is measured.

References
----------
M. Beinhofer, J. Müller, A. Krause, W. Burgard, "Robust Landmark Selection for Mobile Robot
Navigation", IROS 2013, §II.  V. Chvátal, "A greedy heuristic for the set-covering problem", Math.
Oper. Res. 4 (1979) — the cost-effectiveness greedy and its :math:`H(\max_j |S_j|)` ratio (which
also holds for multicover, Dobson 1982).  J. E. Beasley, EJOR 31 (1987) — the OR-Library sets.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Sequence

import numpy as np
import scipy.sparse as sp

from instances.orlib import read_orlib_scp
from solvers import LinearProgram, Model, Result, Status, Verdict, method

from ..common.validation import as_binary_matrix, as_float_array, as_indices, check_int, check_memory
from ..uncertainty import visibility_matrix
from . import methods
from .solution import SetCoverSolution

__all__ = ["SetCoverPlacement"]


@dataclass(frozen=True, eq=False)
class SetCoverPlacement(Model):
    r"""Minimum-cost landmark set such that every demand point is covered at least :math:`r_i` times.

    Parameters
    ----------
    costs : array_like, shape (n,)
        Cost of each candidate location (finite, non-negative).
    coverage : scipy.sparse matrix or array_like of bool, shape (m, n)
        ``coverage[i, j]`` true when candidate ``j`` covers demand point ``i``.  Every row must be
        non-empty.
    requirement : int or array_like of int, shape (m,)
        Cover requirement :math:`r_i \ge 1` (``k + 1`` for robustness to ``k`` missing landmarks).
        A requirement larger than the number of candidates covering a point makes the model
        infeasible (a status, with the point as certificate), not an error.
    candidate_positions, demand_positions : array_like, optional
        Coordinates, for plotting.
    name : str
        Instance name.

    Examples
    --------
    >>> from solvers import solve
    >>> p = SetCoverPlacement.from_sets(costs=[1, 1, 1], covers=[[0, 1], [1, 2], [0, 2]])
    >>> solve(p, "highs").objective
    2.0
    >>> r = solve(p, "greedy"); r.objective, r.status.name
    (2.0, 'FEASIBLE')

    References
    ----------
    Beinhofer et al. 2013, §II (coverage by at least n landmarks); Chvátal 1979 (greedy).
    """

    costs: np.ndarray
    coverage: sp.csr_matrix
    requirement: Any = 1
    candidate_positions: np.ndarray | None = None
    demand_positions: np.ndarray | None = None
    name: str = ""

    def __post_init__(self) -> None:
        c = as_float_array("costs", self.costs, ndim=None, nonnegative=True).ravel()
        if c.size == 0:
            raise ValueError("costs is empty: a set cover needs at least one candidate")
        A = as_binary_matrix("coverage", self.coverage)
        if A.shape[1] != c.size:
            raise ValueError(f"coverage has {A.shape[1]} columns but costs has {c.size} entries")
        if A.shape[0] == 0:
            raise ValueError("coverage has no rows: there is no demand point to cover")
        sizes = np.diff(A.indptr)
        if (sizes == 0).any():
            i = int(np.flatnonzero(sizes == 0)[0])
            raise ValueError(f"coverage row {i} is empty: demand point {i} is covered by no candidate")
        m = A.shape[0]
        req = self.requirement
        if np.ndim(req) == 0:
            r = np.full(m, check_int("requirement", req.item() if isinstance(req, np.ndarray) else req),
                        dtype=np.int64)
        else:
            r = as_indices("requirement", req)
            if r.shape != (m,):
                raise ValueError(f"requirement must be a scalar or have shape ({m},), got {r.shape}")
        if (r < 1).any():
            i = int(np.flatnonzero(r < 1)[0])
            raise ValueError(f"requirement[{i}] = {r[i]} must be at least 1")
        object.__setattr__(self, "costs", c)
        object.__setattr__(self, "coverage", A)
        object.__setattr__(self, "requirement", r)
        for nm, n_exp in (("candidate_positions", c.size), ("demand_positions", m)):
            v = getattr(self, nm)
            if v is not None:
                v = as_float_array(nm, v)
                if v.ndim != 2 or v.shape[0] != n_exp:
                    raise ValueError(f"{nm} must have shape ({n_exp}, 2), got {v.shape}")
                object.__setattr__(self, nm, v)
        if not isinstance(self.name, str):
            raise TypeError(f"name must be a string, got {self.name!r}")

    # ----------------------------------------------------------------- constructors
    @classmethod
    def from_sets(cls, costs: Sequence[float], covers: Sequence[Sequence[int]], requirement: Any = 1,
                  **kw) -> "SetCoverPlacement":
        """From ``covers[i]`` = the candidate indices covering demand point ``i``.

        Examples
        --------
        >>> SetCoverPlacement.from_sets([2, 3], [[0], [0, 1]]).coverage.toarray().tolist()
        [[1.0, 0.0], [1.0, 1.0]]
        """
        n = len(costs)
        if isinstance(covers, (str, bytes)) or not hasattr(covers, "__len__"):
            raise TypeError(f"covers must be a sequence of index sequences, got {covers!r}")
        sets = [as_indices(f"covers[{i}]", s, size=n) for i, s in enumerate(covers)]
        rows = np.concatenate([np.full(s.size, i) for i, s in enumerate(sets)]) if sets else np.zeros(0)
        cols = np.concatenate(sets) if sets else np.zeros(0)
        A = sp.csr_matrix((np.ones(cols.size), (rows.astype(np.int64), cols.astype(np.int64))),
                          shape=(len(covers), n))
        A.data[:] = 1.0
        return cls(costs, A, requirement, **kw)

    @classmethod
    def from_orlib(cls, path, requirement: Any = 1) -> "SetCoverPlacement":
        """Read an OR-Library ``scpXX.txt`` file (:func:`instances.orlib.read_orlib_scp`)."""
        d = read_orlib_scp(path)
        return cls(d.costs, d.incidence, requirement, name=d.name)

    @classmethod
    def from_geometry(cls, candidates, demand_points, sensor_range: float, obstacles=(), *,
                      headings=None, field_of_view: float = 2 * np.pi, costs=None, requirement: Any = 1,
                      name: str = "") -> "SetCoverPlacement":
        """Coverage from geometry: candidate ``j`` covers demand point ``i`` when it lies within
        ``sensor_range``, inside the field of view around ``headings[i]`` and in line of sight
        (segments blocked by the interior of ``obstacles``, shapely polygons).

        Examples
        --------
        >>> import numpy as np
        >>> pts = np.array([[0.0, 0.0], [4.0, 0.0]])
        >>> cands = np.array([[1.0, 1.0], [3.0, 1.0], [9.0, 9.0]])
        >>> p = SetCoverPlacement.from_geometry(cands, pts, sensor_range=2.0)
        >>> p.coverage.toarray().astype(int).tolist()
        [[1, 0, 0], [0, 1, 0]]
        """
        cand = as_float_array("candidates", candidates, ndim=2)
        pts = as_float_array("demand_points", demand_points, ndim=2)
        check_memory("SetCoverPlacement.from_geometry (visibility matrix)", len(pts) * len(cand),
                     3 * 8.0 * len(pts) * len(cand))
        vis = visibility_matrix(pts[:, :2], cand, sensor_range, obstacles, headings=headings,
                                field_of_view=field_of_view)
        costs = np.ones(len(cand)) if costs is None else costs
        return cls(costs, sp.csr_matrix(vis), requirement, candidate_positions=cand,
                   demand_positions=pts[:, :2], name=name)

    # ----------------------------------------------------------------- model interface
    @property
    def num_candidates(self) -> int:
        """Number of candidate locations (columns)."""
        return int(self.costs.size)

    @property
    def num_demand_points(self) -> int:
        """Number of demand points (rows)."""
        return int(self.coverage.shape[0])

    def forms(self):
        return (LinearProgram,)

    def compile(self, form):
        """The MILP :math:`\\min c^\\top x,\\ A x \\ge r,\\ x \\in \\{0,1\\}^n` (column block
        ``"chosen"``, row block ``"cover"``)."""
        if form is not LinearProgram:
            raise TypeError(f"SetCoverPlacement compiles to LinearProgram, not {getattr(form, '__name__', form)}")
        n, m = self.num_candidates, self.num_demand_points
        lp = LinearProgram(c=self.costs, A=self.coverage, row_lower=self.requirement.astype(float),
                           row_upper=np.full(m, np.inf), col_lower=np.zeros(n), col_upper=np.ones(n),
                           integrality=np.ones(n, dtype=bool), col_blocks={"chosen": slice(0, n)},
                           row_blocks={"cover": slice(0, m)})
        return lp, lambda x: self._solution(np.flatnonzero(np.asarray(x) > 0.5))

    def _solution(self, chosen) -> SetCoverSolution:
        return SetCoverSolution(tuple(int(j) for j in sorted(chosen)), self.candidate_positions,
                                self.demand_positions)

    def cover_counts(self, chosen) -> np.ndarray:
        """How many chosen candidates cover each demand point."""
        x = np.zeros(self.num_candidates)
        x[np.asarray(list(chosen), dtype=np.int64)] = 1.0
        return np.asarray(self.coverage @ x).ravel()

    def verify(self, solution: SetCoverSolution) -> Verdict:
        """Each demand point covered at least :math:`r_i` times by distinct valid candidates;
        objective = total cost of the chosen candidates."""
        try:
            chosen = as_indices("chosen", getattr(solution, "chosen", solution), size=self.num_candidates)
        except (TypeError, ValueError) as exc:
            return Verdict(False, None, (str(exc),))
        viol = []
        if np.unique(chosen).size != chosen.size:
            viol.append("a candidate is chosen twice")
        cnt = self.cover_counts(np.unique(chosen))
        short = np.flatnonzero(cnt < self.requirement)
        for i in short[:10]:
            viol.append(f"demand point {i} is covered {int(cnt[i])} times, needs {self.requirement[i]}")
        if short.size > 10:
            viol.append(f"... and {short.size - 10} more under-covered demand points")
        return Verdict(not viol, float(self.costs[np.unique(chosen)].sum()), tuple(viol))

    def infeasibility_certificate(self):
        """The demand points whose requirement exceeds the number of candidates covering them."""
        short = np.flatnonzero(np.diff(self.coverage.indptr) < self.requirement)
        return {"demand_points": short.tolist()} if short.size else None

    def verify_certificate(self, certificate) -> Verdict:
        """Valid when every listed point has fewer covering candidates than its requirement."""
        pts = list((certificate or {}).get("demand_points", []))
        sizes = np.diff(self.coverage.indptr)
        ok = bool(pts) and all(0 <= i < self.num_demand_points and sizes[i] < self.requirement[i] for i in pts)
        return Verdict(ok, None, () if ok else ("certificate lists no point whose requirement exceeds its cover",))

    def to_dict(self) -> dict:
        A = self.coverage
        d = {"costs": self.costs.tolist(), "num_demand_points": self.num_demand_points,
             "indptr": A.indptr.tolist(), "indices": A.indices.tolist(),
             "requirement": self.requirement.tolist(), "name": self.name}
        for nm in ("candidate_positions", "demand_positions"):
            v = getattr(self, nm)
            d[nm] = None if v is None else v.tolist()
        return d

    @classmethod
    def from_dict(cls, d: dict) -> "SetCoverPlacement":
        n = len(d["costs"])
        A = sp.csr_matrix((np.ones(len(d["indices"])), d["indices"], d["indptr"]),
                          shape=(d["num_demand_points"], n))
        return cls(d["costs"], A, d["requirement"], d.get("candidate_positions"), d.get("demand_positions"),
                   d.get("name", ""))

    # ----------------------------------------------------------------- methods
    def _infeasible_result(self):
        cert = self.infeasibility_certificate()
        if cert is None:
            return None
        i = cert["demand_points"][0]
        return Result(Status.INFEASIBLE, certificate=cert,
                      message=f"demand point {i} needs {self.requirement[i]} landmarks but only "
                              f"{int(np.diff(self.coverage.indptr)[i])} candidates cover it")

    greedy_cover = methods.greedy_cover
    remove_redundant = methods.remove_redundant

    _greedy = method("greedy", kind="heuristic")(methods.greedy)
    _local_search = method("local-search", kind="heuristic")(methods.local_search)

    _lp_rounding = method("lp-rounding", kind="bound")(methods.lp_rounding)
