"""Flow network -> linear program: one column per arc, one conservation row per node.

The node–arc incidence matrix is totally unimodular, so LP vertices of integral data are integral and
every flow model can be cross-checked on the LP/MILP back-ends.
"""

from __future__ import annotations

from typing import Callable

import numpy as np

from ..forms import FlowNetwork, LinearProgram

__all__ = ["flow_to_lp", "apply"]


def flow_to_lp(net: FlowNetwork, integral: bool = False) -> LinearProgram:
    """The LP of a min-cost flow network: one column per arc, one conservation row per node.

    Parameters
    ----------
    net : FlowNetwork
    integral : bool
        Mark the flows integer (a MILP); not needed for integral data, since the node–arc incidence
        matrix is totally unimodular and LP vertices are integral.

    Returns
    -------
    LinearProgram
        With column block ``"flow"`` and row block ``"conservation"``; its ``x`` is the arc-flow array.
    """
    E = net.num_arcs
    return LinearProgram(
        c=net.weight,
        A=net.incidence(),
        row_lower=net.supply,
        row_upper=net.supply,
        col_lower=np.zeros(E),
        col_upper=net.capacity,
        integrality=np.full(E, bool(integral)),
        col_blocks={"flow": slice(0, E)},
        row_blocks={"conservation": slice(0, net.num_nodes)},
    )


def _identity(x):
    return np.asarray(x, dtype=float)


def apply(net: FlowNetwork, integral: bool = False) -> tuple[LinearProgram, Callable[[np.ndarray], np.ndarray]]:
    """``(lp, invert)``: the LP of ``net`` and the map from its ``x`` to the arc-flow array (the identity:
    column ``a`` is the flow on arc ``a``).

    Examples
    --------
    >>> net = FlowNetwork(2, tail=[0], head=[1], capacity=[1], weight=[3], supply=[1, -1])
    >>> lp, invert = apply(net)
    >>> lp.num_rows, lp.num_cols, invert([1.0]).tolist()
    (2, 1, [1.0])
    """
    return flow_to_lp(net, integral), _identity
