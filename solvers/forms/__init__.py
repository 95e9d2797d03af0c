"""Intermediate forms: the shapes that models compile to and back-ends accept.

Every form is a frozen dataclass of numpy / scipy.sparse data, validated at construction.  A form is
solvable directly (``solve(form, "highs")``); its solution is then the raw one: the ``x`` vector of a
:class:`LinearProgram`, the arc-flow array of a :class:`FlowNetwork`, the node order of a
:class:`TourProblem` or a :class:`CoveringTourProblem`, the ``x`` vector of a :class:`QuadraticProgram`, the visiting points of a
:class:`TouringProblem`.

The bridges between forms (flow → LP, tour → MTZ MILP, open → closed tour, GTSP → TSP) live in
:mod:`solvers.reductions`.
"""

from .base import Form, float_vector, objective_of
from .covering import CoveringTourProblem
from .flow import FlowNetwork
from .linear import LinearProgram
from .quadratic import QuadraticProgram
from .tour import TourProblem
from .touring import Stop, TouringProblem

__all__ = ["Form", "LinearProgram", "FlowNetwork", "TourProblem", "QuadraticProgram", "TouringProblem", "Stop",
           "CoveringTourProblem",
           "objective_of",
           "float_vector"]
