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

import ctypes
import threading
import time
from dataclasses import dataclass
from fractions import Fraction

import numpy as np

from ..errors import UnsupportedForm
from ..forms import FlowNetwork
from ..registry import Backend
from ..result import Result, Status

__all__ = ["solve_flow", "integer_flow_data", "integer_scale", "IntegerFlowData", "scaled_input", "run_in_thread",
           "STATUS_TABLE"]

BACKENDS = [
    Backend("networkx", FlowNetwork, "solvers.backends.networkx_flow:solve_flow", ("networkx",), "", "exact",
            "networkx network simplex (pure Python; integer-scaled data)"),
]

#: largest common denominator accepted when scaling rationals to integers
MAX_DENOMINATOR = 10**6

#: magnitudes above this (the exact-integer range of a double, 2**53) are refused after scaling
_MAX_INT = 2**53


def integer_scale(values: np.ndarray, name: str, max_denominator: int = MAX_DENOMINATOR) -> tuple[np.ndarray, int]:
    """The least ``D`` with ``values * D`` all integers (to double precision), and those integers.

    ``D`` is the least common multiple of the values' denominators, found by at most ~20 vectorised
    passes (each pass multiplies ``D`` by the denominator of the first value still fractional).

    Parameters
    ----------
    values : ndarray
        Finite values.
    name : str
        Field name for error messages.
    max_denominator : int
        Largest ``D`` accepted.

    Returns
    -------
    scaled : ndarray of int64
    D : int

    Raises
    ------
    UnsupportedForm
        The values are not rationals whose common denominator is at most ``max_denominator`` (to
        ~45 ulps: ``sqrt(2)`` is refused, ``0.1`` and ``1/3`` are not), or a scaled value leaves the
        exact-integer range of a double.

    Examples
    --------
    >>> import numpy as np
    >>> integer_scale(np.array([0.5, 0.25, 3.0]), "weight")
    (array([ 2,  1, 12]), 4)
    >>> integer_scale(np.array([1 / 3, 2.0]), "weight")[1]
    3
    """
    v = np.asarray(values, dtype=float)
    D = 1
    while True:
        s = v * D
        r = np.round(s)
        off = np.abs(s - r) > 1e-14 * np.maximum(1.0, np.abs(s))  # ~45 ulps: rounding, not approximation
        if not off.any():
            break
        i = int(np.flatnonzero(off)[0])
        q = Fraction(float(s[i])).limit_denominator(max_denominator).denominator
        D *= q
        if q == 1 or D > max_denominator:
            raise UnsupportedForm(
                f"{name}[{i}] = {v[i]!r} is not a rational whose common denominator with the rest stays "
                f"<= {max_denominator}; this back-end needs integer-scalable data (use an LP back-end)")
    if r.size and np.abs(r).max() >= _MAX_INT:
        raise UnsupportedForm(f"{name} scaled by {D} exceeds 2**53 in magnitude; use an LP back-end")
    return r.astype(np.int64), D


@dataclass(frozen=True)
class IntegerFlowData:
    """A :class:`FlowNetwork` scaled to integers.

    ``capacity`` holds ``-1`` where the arc's capacity is infinite (see ``infinite``); the original
    flow of arc ``a`` is ``flow[a] / flow_scale`` and its cost ``weight / cost_scale``.
    """

    tail: np.ndarray
    head: np.ndarray
    capacity: np.ndarray
    infinite: np.ndarray
    weight: np.ndarray
    supply: np.ndarray
    flow_scale: int
    cost_scale: int

    def safe_capacity(self) -> int:
        """A finite capacity no optimal flow needs to exceed on an infinite arc, unless some
        negative-cost cycle uses only infinite arcs (then the problem is unbounded when feasible).

        In a flow decomposition of an optimal flow (with zero-cost all-infinite cycles removed), an
        arc carries at most the total path flow (the positive supply) plus the flow of cycles, each
        of which passes through a finite arc: ``sum(supply > 0) + sum(finite capacities)``.
        """
        finite = int(self.capacity[~self.infinite].sum()) if (~self.infinite).any() else 0
        return int(self.supply[self.supply > 0].sum()) + finite + 1


def integer_flow_data(net: FlowNetwork, max_denominator: int = MAX_DENOMINATOR) -> IntegerFlowData:
    """Scale ``net`` to integers: costs by one factor, capacities and supplies by another.

    Raises
    ------
    UnsupportedForm
        The data are not rationals of small denominator, or overflow after scaling.

    Examples
    --------
    >>> from solvers import FlowNetwork
    >>> net = FlowNetwork(2, tail=[0], head=[1], capacity=[1.5], weight=[0.1], supply=[0.5, -0.5])
    >>> d = integer_flow_data(net)
    >>> d.capacity.tolist(), d.supply.tolist(), d.weight.tolist(), d.flow_scale, d.cost_scale
    ([3], [1, -1], [1], 2, 10)
    """
    infinite = ~np.isfinite(net.capacity)
    finite_cap = net.capacity[~infinite]
    flow_values, flow_scale = integer_scale(np.concatenate([finite_cap, net.supply]),
                                            "capacity/supply", max_denominator)
    capacity = np.full(net.num_arcs, -1, dtype=np.int64)
    capacity[~infinite] = flow_values[:finite_cap.size]
    supply = flow_values[finite_cap.size:]
    weight, cost_scale = integer_scale(net.weight, "weight", max_denominator)
    data = IntegerFlowData(net.tail, net.head, capacity, infinite, weight, supply, flow_scale, cost_scale)
    total = float(np.abs(weight).max(initial=0)) * float(data.safe_capacity()) * max(1, net.num_arcs)
    if total >= 2.0**62:
        raise UnsupportedForm(f"the scaled flow network's costs may overflow 64-bit integers (~{total:.3g}); "
                              "use an LP back-end")
    return data


def scaled_input(net: FlowNetwork, backend: str, inner, options: dict) -> IntegerFlowData:
    """Check a flow back-end's arguments (no inner solver; only ``max_denominator``) and scale ``net``."""
    if inner is not None:
        raise UnsupportedForm(f"back-end {backend!r} for FlowNetwork has no inner solvers, got {inner!r}")
    unknown = set(options) - {"max_denominator"}
    if unknown:
        raise TypeError(f"{backend} back-end: unknown options {sorted(unknown)}")
    return integer_flow_data(net, options.get("max_denominator", MAX_DENOMINATOR))


class _Deadline(BaseException):
    """Raised asynchronously in a worker thread whose time limit has passed."""


def run_in_thread(fn, time_limit: float | None):
    """Run ``fn()`` in a worker thread for at most ``time_limit`` seconds.

    Returns ``(finished, value, elapsed)``; exceptions of ``fn`` are re-raised.  When the limit passes,
    an exception is raised asynchronously in the worker so pure-Python work stops at its next bytecode
    (native code that holds the GIL cannot be interrupted this way; it finishes first).

    Examples
    --------
    >>> run_in_thread(lambda: 6 * 7, 5.0)[:2]
    (True, 42)
    """
    box: dict = {}

    def work():
        try:
            box["value"] = fn()
        except _Deadline:
            box["deadline"] = True
        except BaseException as exc:  # handed to the caller
            box["error"] = exc

    t0 = time.perf_counter()
    worker = threading.Thread(target=work, name="navopt-flow-worker", daemon=True)
    worker.start()
    worker.join(time_limit)
    if worker.is_alive():
        ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(worker.ident), ctypes.py_object(_Deadline))
        worker.join(5.0)
        return False, None, time.perf_counter() - t0
    if "error" in box:
        raise box["error"]
    return "value" in box, box.get("value"), time.perf_counter() - t0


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


def solve_flow(net: FlowNetwork, *, time_limit=None, seed=None, threads=None, inner=None, **options) -> Result:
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
    **options
        ``max_denominator`` (int) for the integer scaling.

    Returns
    -------
    Result
        ``solution`` is the arc-flow array (in the network's own units).

    Raises
    ------
    UnsupportedForm
        Data that cannot be scaled exactly to integers.
    """
    data = scaled_input(net, "networkx", inner, options)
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
