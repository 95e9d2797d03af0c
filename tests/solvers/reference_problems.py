"""A battery of small reference programs and flow networks with known answers.

Every case is worked out by hand (the arithmetic is in its comment), in the spirit of cvxpy's shared
solver test problems and MathOptInterface's conformance suite.  :mod:`tests.solvers.test_battery` runs
each case against every installed back-end that accepts its form; the flow cases also run through
the LP back-ends via :func:`solvers.flow_to_lp`; the covering tour cases run on every back-end of
:class:`~solvers.forms.CoveringTourProblem`.
"""

from __future__ import annotations

import bz2
import pickle
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from solvers import FlowNetwork, LinearProgram, Status
from solvers.forms import CoveringTourProblem

INF = np.inf


@dataclass(frozen=True)
class Case:
    """A reference problem: the form, the status every exact back-end must report, and the optimum."""

    name: str
    form: object
    status: Status
    objective: float | None = None

    def __repr__(self) -> str:  # pytest ids
        return self.name


def _lp(name, status, objective=None, **kw) -> Case:
    return Case(name, LinearProgram(**kw), status, objective)


LP_CASES = [
    # x + 2y <= 4, 3x + y <= 6: the vertex x = 8/5, y = 6/5 gives -(8/5 + 6/5) = -14/5.
    _lp("lp_two_rows", Status.OPTIMAL, -2.8, c=[-1, -1], A=[[1, 2], [3, 1]], row_lower=[-INF, -INF],
        row_upper=[4, 6]),
    # free x, y with x + y = 2 and x - y >= -4: min x - y = -4 (x = -1, y = 3); offset 1.5.
    _lp("lp_free_columns_equality", Status.OPTIMAL, -2.5, c=[1, -1], A=[[1, 1], [1, -1]], row_lower=[2, -4],
        row_upper=[2, INF], col_lower=[-INF, -INF], col_upper=[INF, INF], c0=1.5),
    # x in [-3, 5], y in [-2, 2], x + y >= -4: min x + 2y = -3 - 4 = -7 needs x + y = -5 < -4, so
    # y = -2, x = -2 gives -6; or x = -3, y = -1 gives -5: optimum -6 (y as low as possible).
    _lp("lp_negative_lower_bounds", Status.OPTIMAL, -6.0, c=[1, 2], A=[[1, 1]], row_lower=[-4], row_upper=[INF],
        col_lower=[-3, -2], col_upper=[5, 2]),
    # ranged row 1 <= x + y <= 3 with y >= 0.5: min -x = -2.5.
    _lp("lp_ranged_row", Status.OPTIMAL, -2.5, c=[-1, 0], A=[[1, 1]], row_lower=[1], row_upper=[3],
        col_lower=[0, 0.5]),
    # fixed column x = 2, min x + y with y >= 3 - x: 2 + 1 = 3.
    _lp("lp_fixed_column", Status.OPTIMAL, 3.0, c=[1, 1], A=[[1, 1]], row_lower=[3], row_upper=[INF],
        col_lower=[2, 0], col_upper=[2, INF]),
    _lp("lp_infeasible", Status.INFEASIBLE, c=[1, 1], A=[[1, 1], [1, 1]], row_lower=[-INF, 2],
        row_upper=[1, INF]),
    # min -x with x - y <= 1: x = y + 1 grows without end.
    _lp("lp_unbounded", Status.UNBOUNDED, c=[-1, 0], A=[[1, -1]], row_lower=[-INF], row_upper=[1]),
    # no columns, no rows: the optimum is the offset.
    _lp("lp_empty", Status.OPTIMAL, 3.0, c=np.zeros(0), A=np.zeros((0, 0)), row_lower=np.zeros(0),
        row_upper=np.zeros(0), c0=3.0),
    # no columns, but a row 1 <= 0 <= 2 that the empty sum violates.
    _lp("lp_no_columns_infeasible_row", Status.INFEASIBLE, c=np.zeros(0), A=np.zeros((1, 0)), row_lower=[1],
        row_upper=[2]),
    # a column in no row and no objective (solvers may leave it unset): min x with x >= 1.
    _lp("lp_unused_column", Status.OPTIMAL, 1.0, c=[1, 0], A=[[1, 0]], row_lower=[1], row_upper=[INF],
        col_lower=[0, -1], col_upper=[INF, 4]),
    # bounds only, no rows: x in [-1, 2], y in [0, 3], min x - y = -1 - 3 = -4.
    _lp("lp_bounds_only", Status.OPTIMAL, -4.0, c=[1, -1], A=np.zeros((0, 2)), row_lower=np.zeros(0),
        row_upper=np.zeros(0), col_lower=[-1, 0], col_upper=[2, 3]),
    # nothing to optimise: zero objective, one empty row 0 in [-1, 1]; any point of the box will do.
    _lp("lp_zero_objective_empty_row", Status.OPTIMAL, 0.0, c=[0, 0], A=np.zeros((1, 2)), row_lower=[-1],
        row_upper=[1], col_lower=[1, -2], col_upper=[2, -1]),
    # the classic: max x + y s.t. -x + y <= 1, 3x + 2y <= 12, 2x + 3y <= 12. LP optimum (2.4, 2.4) = 4.8,
    # integer optimum 4 (e.g. (2, 2)).
    _lp("milp_differs_from_lp", Status.OPTIMAL, -4.0, c=[-1, -1], A=[[-1, 1], [3, 2], [2, 3]],
        row_lower=[-INF] * 3, row_upper=[1, 12, 12], integrality=[True, True]),
    # 0-1 knapsack: values 10, 13, 7, 8, weights 3, 4, 2, 3, capacity 7: items {0, 1} give 23
    # (the LP relaxation gives 23.5).
    _lp("milp_knapsack", Status.OPTIMAL, -23.0, c=[-10, -13, -7, -8], A=[[3, 4, 2, 3]], row_lower=[-INF],
        row_upper=[7], col_upper=[1, 1, 1, 1], integrality=[True] * 4),
    # integer x in [-5, 5], 2x >= -7: min x = -3 (LP: -3.5); continuous y in [0, 1] costs 0.5; offset -1.
    _lp("milp_negative_integer_offset", Status.OPTIMAL, -3.5, c=[1, 0.5], A=[[2, 0], [0, 1]],
        row_lower=[-7, 1], row_upper=[INF, INF], col_lower=[-5, 0], col_upper=[5, 1],
        integrality=[True, False], c0=-1.0),
    # 2x = 1 has no integer solution.
    _lp("milp_infeasible", Status.INFEASIBLE, c=[1], A=[[2]], row_lower=[1], row_upper=[1],
        integrality=[True]),
]


def _flow(name, status, objective=None, **kw) -> Case:
    return Case(name, FlowNetwork(**kw), status, objective)


FLOW_CASES = [
    # 0 -> 2 direct costs 5, via 1 costs 2; two units, capacities 1: 2 + 5 = 7.
    _flow("flow_two_paths", Status.OPTIMAL, 7.0, num_nodes=3, tail=[0, 0, 1], head=[1, 2, 2],
          capacity=[1, 1, 1], weight=[1, 5, 1], supply=[2, 0, -2]),
    # three parallel arcs 0 -> 1 (cap 1 cost 1, cap 2 cost 3, cap inf cost 5), 4 units: 1 + 6 + 5 = 12.
    _flow("flow_parallel_arcs", Status.OPTIMAL, 12.0, num_nodes=2, tail=[0, 0, 0], head=[1, 1, 1],
          capacity=[1, 2, INF], weight=[1, 3, 5], supply=[4, -4]),
    # a chain of infinite arcs 0 -> 1 -> 2 (costs 2, 3) and a direct arc of cost 6 and capacity 1,
    # 5 units: 1 * 6 + 4 * 5 = 26 > 5 * 5 = 25, so all on the chain: 25.
    _flow("flow_infinite_capacity", Status.OPTIMAL, 25.0, num_nodes=3, tail=[0, 1, 0], head=[1, 2, 2],
          capacity=[INF, INF, 1], weight=[2, 3, 6], supply=[5, 0, -5]),
    # 3 units through capacity 1 + 1.
    _flow("flow_infeasible_supply", Status.INFEASIBLE, num_nodes=3, tail=[0, 1], head=[1, 2],
          capacity=[1, 2], weight=[1, 1], supply=[3, 0, -3]),
    # a sink that no arc reaches.
    _flow("flow_unreachable_sink", Status.INFEASIBLE, num_nodes=3, tail=[0], head=[1], capacity=[5],
          weight=[1], supply=[2, -1, -1]),
    # a negative cycle 0 -> 1 -> 0 of infinite arcs: unbounded.
    _flow("flow_unbounded_cycle", Status.UNBOUNDED, num_nodes=2, tail=[0, 1], head=[1, 0], capacity=[INF, INF],
          weight=[1, -2], supply=[1, -1]),
    # a negative cycle 0 -> 1 -> 2 -> 0 (cost 1 + 1 - 5) closed by an arc of capacity 5, no supply:
    # the arc 2 -> 0 carries at most 5 units and every cycle through it (0 -> 1 -> 2 -> 0, or
    # 0 -> 2 -> 0 over the arc of cost 2) costs -3 per unit: -15.
    _flow("flow_negative_cycle_finite", Status.OPTIMAL, -15.0, num_nodes=3, tail=[0, 1, 2, 0],
          head=[1, 2, 0, 2], capacity=[INF, INF, 5, 3], weight=[1, 1, -5, 2], supply=[0, 0, 0]),
    # a negative self-loop of capacity 3 (cost -2) fills up: -6, plus 1 unit 0 -> 1 at cost 4: -2.
    _flow("flow_self_loop", Status.OPTIMAL, -2.0, num_nodes=2, tail=[0, 0], head=[0, 1], capacity=[3, INF],
          weight=[-2, 4], supply=[1, -1]),
    # node 2's only arc is a self-loop (its LP row holds just an explicit zero); it stays empty: 4.
    _flow("flow_lone_self_loop", Status.OPTIMAL, 4.0, num_nodes=3, tail=[0, 2], head=[1, 2], capacity=[1, 2],
          weight=[4, 1], supply=[1, -1, 0]),
    # rational data: 0.5 units over an arc of capacity 1.5 and cost 0.1 plus an arc of cost 1/4 and
    # capacity 0.25 that is dearer: 0.05.
    _flow("flow_rational_data", Status.OPTIMAL, 0.05, num_nodes=2, tail=[0, 0], head=[1, 1], capacity=[1.5, 0.25],
          weight=[0.1, 0.25], supply=[0.5, -0.5]),
    # an isolated node with no supply and a zero-supply network: nothing flows.
    _flow("flow_zero_supply", Status.OPTIMAL, 0.0, num_nodes=3, tail=[0], head=[1], capacity=[1], weight=[3],
          supply=[0, 0, 0]),
]


def _cover(name, objective, distances, groups, depot=None) -> Case:
    return Case(name, CoveringTourProblem(np.asarray(distances, dtype=float), groups, depot), Status.OPTIMAL,
                objective)


_RECT = np.array([[0, 0], [4, 0], [4, 3], [0, 3], [2, 1.5]], float)  # a 4 x 3 rectangle and its centre
_LINE = np.abs(np.subtract.outer(np.arange(6.0), np.arange(6.0)))  # nodes 0..5 on a line

COVERING_CASES = [
    # depot 0 at a corner; groups {1,2}, {2,3}, {1,3} need two of the other corners: every such
    # triangle is 3 + 4 + 5 = 12 (the centre, in no group, cannot help: it lies inside).
    _cover("cover_rectangle_depot", 12.0, np.hypot(*(_RECT[:, None] - _RECT[None]).transpose(2, 0, 1)),
           [[1, 2], [2, 3], [1, 3]], depot=0),
    # node 2 is in both groups: the tour [2] has length 0.
    _cover("cover_one_node", 0.0, _LINE[:4, :4], [[1, 2], [2, 3]]),
    # depot 0 and a group {3, 5}: out to 3 and back, 2 * 3 = 6 (a tour of two nodes).
    _cover("cover_two_nodes_depot", 6.0, _LINE, [[3, 5]], depot=0),
    # on a line every tour from 0 through 3 costs at least 2 * 3; 0-1-2-3 covers {1,5}, {2,4}, {3}: 6.
    _cover("cover_line_overlapping", 6.0, _LINE, [[1, 5], [2, 4], [3]], depot=0),
    # groups that partition the nodes (the GTSP): 1 -> 3 -> 2 -> 1 = 2 + 5 + 3 = 10; with the depot 0
    # the best is 0 -> 3 -> 4 -> 0 = 3 + 5 + 3 = 11 (0-1-3-4 also gives 1 + 2 + 5 + 3 = 11).
    _cover("cover_partition", 10.0, [[0, 1, 4, 3, 3], [1, 0, 3, 2, 4], [4, 3, 0, 5, 2], [3, 2, 5, 0, 5],
                                     [3, 4, 2, 5, 0]], [[0, 1], [2, 4], [3]]),
    _cover("cover_partition_depot", 11.0, [[0, 1, 4, 3, 3], [1, 0, 3, 2, 4], [4, 3, 0, 5, 2], [3, 2, 5, 0, 5],
                                           [3, 4, 2, 5, 0]], [[0, 1], [2, 4], [3]], depot=0),
    # no triangle inequality: 0-1 costs 10 but 0 -> 2 -> 1 -> 3 -> 0 costs 1 + 1 + 1 + 1 = 4 through
    # nodes of no group (0 -> 1 -> 0 costs 20, 0 -> 2 -> 1 -> 0 costs 12).
    _cover("cover_non_metric_shortcut", 4.0, [[0, 10, 1, 1], [10, 0, 1, 1], [1, 1, 0, 10], [1, 1, 10, 0]],
           [[1]], depot=0),
    # asymmetric: 0 -> 1 -> 2 -> 0 costs 1 + 1 + 1 = 3, the other direction 5 + 5 + 2 = 12
    # (the exact back-end refuses asymmetric matrices; the heuristics take it).
    _cover("cover_asymmetric", 3.0, [[0, 1, 5], [2, 0, 1], [1, 5, 0]], [[1], [2]], depot=0),
]

#: networkx's NETGEN instance (installed with networkx) and its optimum from networkx's own test
NETGEN_OPTIMUM = 6749969302


def netgen_network() -> FlowNetwork:
    """``networkx/algorithms/flow/tests/netgen-2.gpickle.bz2`` as a :class:`FlowNetwork`, loaded the
    way networkx's own ``test_mincost.py`` loads it."""
    import networkx as nx

    path = Path(nx.__file__).parent / "algorithms" / "flow" / "tests" / "netgen-2.gpickle.bz2"
    with bz2.BZ2File(path, "rb") as f:
        g = pickle.load(f)
    nodes = list(g.nodes)
    index = {v: i for i, v in enumerate(nodes)}
    edges = list(g.edges(data=True))
    return FlowNetwork(
        len(nodes),
        tail=[index[u] for u, _, _ in edges],
        head=[index[v] for _, v, _ in edges],
        capacity=[d.get("capacity", INF) for _, _, d in edges],
        weight=[d.get("weight", 0) for _, _, d in edges],
        supply=[-g.nodes[v].get("demand", 0) for v in nodes],
        node_labels=nodes,
    )


def market_split(rows: int = 4, seed: int = 0) -> LinearProgram:
    """A market-split MILP (Cornuéjols & Dawande 1999): ``a x + s⁺ - s⁻ = floor(sum a / 2)`` over
    ``10 (rows - 1)`` binaries, minimising the slack.  Tiny but notoriously hard for branch and bound,
    so a 0.01 s limit cannot be met with a proof of optimality."""
    rng = np.random.default_rng(seed)
    n = 10 * (rows - 1)
    a = rng.integers(0, 100, (rows, n))
    d = a.sum(axis=1) // 2
    return LinearProgram(
        c=np.r_[np.zeros(n), np.ones(2 * rows)],
        A=np.hstack([a, np.eye(rows), -np.eye(rows)]),
        row_lower=d, row_upper=d,
        col_upper=np.r_[np.ones(n), np.full(2 * rows, INF)],
        integrality=np.r_[np.ones(n, dtype=bool), np.zeros(2 * rows, dtype=bool)],
    )
