"""The parsed TSPLIB instance: its data, its distance matrix and its tour problem."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Sequence

import numpy as np

from solvers.forms import TourProblem

from .distances import tsplib_distances
from .known import REFERENCE_EDGE_WEIGHT_TYPE, REFERENCE_WITHOUT_FIXED_EDGES, known_optimum


@dataclass(frozen=True, eq=False)
class TSPLIBInstance:
    """A parsed TSPLIB problem.

    Attributes
    ----------
    name, type, comment : str
        From the specification part (``type`` is ``TSP``, ``ATSP``, ...).
    dimension : int
        Number of nodes ``n``; nodes are 0-based here (TSPLIB's are 1-based).
    edge_weight_type, edge_weight_format : str
        As in the file (``edge_weight_format`` is ``""`` when absent).
    coordinates : ndarray, shape (n, 2 or 3) or None
        ``NODE_COORD_SECTION`` (in node order).
    display_coordinates : ndarray or None
        ``DISPLAY_DATA_SECTION`` (drawing positions for explicit instances).
    weights : ndarray, shape (n, n) or None
        The full matrix of an ``EXPLICIT`` instance.
    fixed_edges : tuple of (int, int)
        ``FIXED_EDGES_SECTION`` (0-based).
    path : str
        The file read ("" when parsed from text).
    """
    name: str
    type: str
    dimension: int
    edge_weight_type: str
    edge_weight_format: str = ""
    comment: str = ""
    coordinates: np.ndarray | None = None
    display_coordinates: np.ndarray | None = None
    weights: np.ndarray | None = None
    fixed_edges: tuple[tuple[int, int], ...] = ()
    path: str = ""
    _cache: dict = field(default_factory=dict, repr=False)

    @property
    def n(self) -> int:
        """Number of nodes."""
        return self.dimension

    def distance_matrix(self) -> np.ndarray:
        """The ``(n, n)`` int64 distance matrix with TSPLIB's rounding (computed once)."""
        if "d" not in self._cache:
            if self.edge_weight_type == "EXPLICIT":
                d = np.array(self.weights, dtype=np.int64)
            else:
                d = tsplib_distances(self.coordinates, self.edge_weight_type)
            d.setflags(write=False)
            self._cache["d"] = d
        return self._cache["d"]

    def tour_length(self, order: Sequence[int]) -> int:
        """Length of the closed tour ``order`` (0-based nodes)."""
        o = np.asarray(order, dtype=np.int64)
        d = self.distance_matrix()
        return int(d[o, np.roll(o, -1)].sum())

    @property
    def plot_coordinates(self) -> np.ndarray | None:
        """Coordinates to draw with: node coordinates, else display data, else None."""
        return self.coordinates if self.coordinates is not None else self.display_coordinates

    @property
    def key(self) -> str:
        """The instance's name for reference tables: the file's stem (``linhp318``'s ``NAME`` is
        ``lin318``), else ``NAME`` without a ``.tsp`` suffix."""
        if self.path:
            return Path(self.path).name.split(".")[0]
        return self.name.split(".")[0]

    @property
    def known_optimum(self) -> int | None:
        """The proven optimum from ``bestSolutions.txt`` beside the file or ``known_values.csv``;
        None when unknown, or when the reference value is for another ``EDGE_WEIGHT_TYPE`` than the
        file's (the shared ``dsj1000.tsp`` says ``CEIL_2D``, its reference 18659688 is ``EUC_2D``)."""
        ref_type = REFERENCE_EDGE_WEIGHT_TYPE.get(self.key)
        if ref_type is not None and ref_type != self.edge_weight_type:
            return None
        return known_optimum(self.key, Path(self.path).parent if self.path else None)

    @property
    def optimal_tour_length(self) -> int | None:
        """The length of an optimal closed tour: :attr:`known_optimum`, plus the fixed edges' lengths
        where the reference value leaves them out (``linhp318``'s 41345 is the Hamiltonian path
        between the ends of its fixed edge, whose length 3869 it does not count: tours are 45214)."""
        opt = self.known_optimum
        if opt is None or self.key not in REFERENCE_WITHOUT_FIXED_EDGES:
            return opt
        d = self.distance_matrix()
        return opt + int(sum(d[a, b] for a, b in self.fixed_edges))

    def to_tour_problem(self):
        """The :class:`solvers.TourProblem` of this instance (fixed edges included)."""
        return TourProblem(self.distance_matrix(), fixed_edges=self.fixed_edges or None)
