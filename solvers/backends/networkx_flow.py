"""networkx's network simplex for :class:`~solvers.forms.FlowNetwork`, and the integer scaling that
the combinatorial flow back-ends share.

``nx.network_simplex`` is exact on integers but unreliable with floats, so the network is first
scaled to integers (:func:`integer_flow_data`): costs by one factor, capacities and supplies by
another, each the least common denominator of the data when every value is a rational of small
denominator (``0.25``, ``1/3`` to double precision, ...).  Data that are not such rationals are
refused with :class:`~solvers.errors.UnsupportedForm` rather than solved approximately.

The algorithm is pure Python (about ten minutes at 10⁵ arcs), so a time limit matters: the solve
runs in a worker thread that is joined with the limit as timeout; when the limit is hit, an
exception is raised asynchronously inside the worker (which stops it at its next bytecode, so no
computation is left running) and the result is ``NO_SOLUTION``.  Network simplex has no useful
intermediate solution or bound to return.

Examples
--------
>>> from solvers import FlowNetwork, solve
>>> net = FlowNetwork(3, tail=[0, 0, 1], head=[1, 2, 2], capacity=[1, 1, 1], weight=[1, 5, 1],
...                   supply=[2, 0, -2])
>>> r = solve(net, "networkx")
>>> r.status.name, r.objective, r.solution.tolist()
('OPTIMAL', 7.0, [1.0, 1.0, 1.0])
"""

from __future__ import annotations

import numpy as np

from ..forms import FlowNetwork
from ..registry import Backend
from ..result import Result, Status
from ._shared import MAX_DENOMINATOR, IntegerFlowData, run_in_thread, scaled_input

__all__ = ["solve_flow", "STATUS_TABLE"]
from ._shared import integer_scalable_flow_only

BACKENDS = [
    Backend("networkx", FlowNetwork, "solvers.backends.networkx_flow:solve_flow", ("networkx",), "", "exact",
            "networkx network simplex (pure Python; integer-scaled data)", accepts=integer_scalable_flow_only),
]


#: native outcome (the exception class name, or ``"solved"``) → :class:`Status`
STATUS_TABLE = {
    "solved": Status.OPTIMAL,
    "NetworkXUnfeasible": Status.INFEASIBLE,
    "NetworkXUnbounded": Status.UNBOUNDED,
    "deadline": Status.NO_SOLUTION,
}


def _network_simplex(data: IntegerFlowData, num_nodes: int):
    import networkx as nx

    g = nx.MultiDiGraph()
    g.add_nodes_from((v, {"demand": -int(b)}) for v, b in enumerate(data.supply.tolist()))
    tails, heads = data.tail.tolist(), data.head.tolist()
    weights, caps, inf = data.weight.tolist(), data.capacity.tolist(), data.infinite.tolist()
    g.add_edges_from((tails[a], heads[a], a, {"weight": weights[a]} if inf[a] else
                      {"weight": weights[a], "capacity": caps[a]}) for a in range(len(tails)))
    try:
        _, flow_dict = nx.network_simplex(g)
    except (nx.NetworkXUnfeasible, nx.NetworkXUnbounded) as exc:
        return type(exc).__name__, None, str(exc)
    flow = np.fromiter((flow_dict[t][h][a] for a, (t, h) in enumerate(zip(tails, heads))), dtype=float,
                       count=len(tails))
    return "solved", flow, ""


def solve_flow(net: FlowNetwork, *, time_limit=None, seed=None, threads=None, inner=None, verbose: bool = False,
               max_denominator: int = MAX_DENOMINATOR) -> Result:
    """Solve a min-cost flow with ``networkx.network_simplex`` on integer-scaled data.

    Parameters
    ----------
    net : FlowNetwork
    time_limit : float, optional
        Seconds; the worker thread is stopped when it passes and the status is ``NO_SOLUTION``.
    seed, threads
        Network simplex is deterministic and single-threaded; both are accepted and ignored.
    inner : None
        No inner solvers.
    verbose : bool
        Accepted for uniformity: network simplex has no log.
    max_denominator : int
        Largest denominator of the integer scaling.

    Returns
    -------
    Result
        ``solution`` is the arc-flow array (in the network's own units).

    Raises
    ------
    UnsupportedForm
        Data that cannot be scaled exactly to integers.
    """
    data = scaled_input(net, "networkx", inner, max_denominator)
    finished, value, elapsed = run_in_thread(lambda: _network_simplex(data, net.num_nodes), time_limit)
    if not finished:
        return Result(STATUS_TABLE["deadline"],
                      message=f"networkx: time limit {time_limit} s hit; network simplex stopped")
    outcome, flow, text = value
    status = STATUS_TABLE[outcome]
    if flow is None:
        return Result(status, message=f"networkx: {outcome}: {text}")
    flow = flow / data.flow_scale
    objective = net.objective(flow)
    return Result(status, objective=objective, bound=objective, solution=flow,
                  message=f"networkx: network simplex (flow scale {data.flow_scale}, cost scale {data.cost_scale})")
