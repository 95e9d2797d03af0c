"""TSPLIB95 reader and writer: ``.tsp`` / ``.atsp`` problems and ``.tour`` / ``.opt.tour`` tours.

Supported: the specification part (``NAME``, ``TYPE`` TSP/ATSP/TOUR, ``COMMENT``, ``DIMENSION``,
``EDGE_WEIGHT_TYPE``, ``EDGE_WEIGHT_FORMAT``, ``NODE_COORD_TYPE``, ``DISPLAY_DATA_TYPE``), and the
sections ``NODE_COORD_SECTION``, ``EDGE_WEIGHT_SECTION`` (every ``EDGE_WEIGHT_FORMAT``:
``FULL_MATRIX``, ``UPPER_ROW``, ``LOWER_ROW``, ``UPPER_DIAG_ROW``, ``LOWER_DIAG_ROW`` and their
``_COL`` forms), ``FIXED_EDGES_SECTION``, ``DISPLAY_DATA_SECTION``, ``TOUR_SECTION`` and ``EOF``.

Distances follow TSPLIB95 §2 exactly, with ``nint(x) = int(x + 0.5)``:

* ``EUC_2D`` / ``EUC_3D``: ``nint(sqrt(dx² + dy² [+ dz²]))``; ``CEIL_2D``: ``ceil(sqrt(dx² + dy²))``;
  ``MAN_2D/3D``: ``nint(|dx| + |dy| [+ |dz|])``; ``MAX_2D/3D``: ``max(nint(|dx|), nint(|dy|) [, ...])``;
* ``ATT`` (pseudo-Euclidean): ``r = sqrt((dx² + dy²) / 10)``, ``t = nint(r)``, ``t + 1`` if ``t < r`` else ``t``;
* ``GEO``: degrees truncated, ``lat = π (deg + 5 (x - deg) / 3) / 180`` with ``π = 3.141592``,
  ``d = int(RRR · acos(½((1 + q1) q2 - (1 - q1) q3)) + 1)`` with ``RRR = 6378.388``,
  ``q1 = cos(lon_i - lon_j)``, ``q2 = cos(lat_i - lat_j)``, ``q3 = cos(lat_i + lat_j)``.

Malformed files raise :class:`instances.ParseError` naming the file and the line.

References
----------
.. [1] G. Reinelt (1995), "TSPLIB 95", Universität Heidelberg (the format and distance functions).

Examples
--------
>>> import io
>>> text = '''NAME : tiny
... TYPE : TSP
... DIMENSION : 3
... EDGE_WEIGHT_TYPE : EUC_2D
... NODE_COORD_SECTION
... 1 0 0
... 2 3 4
... 3 0 4
... EOF
... '''
>>> inst = parse_tsplib(text, path="tiny.tsp")
>>> inst.distance_matrix().tolist()
[[0, 5, 4], [5, 0, 3], [4, 3, 0]]
>>> inst.tour_length([0, 1, 2])
12
"""

from .distances import EDGE_WEIGHT_TYPES, tsplib_distances
from .instance import TSPLIBInstance
from .known import REFERENCE_OTHER_EVALUATION, known_optimum, mtsp_known_values, tsplib_instances
from .parser import (EDGE_WEIGHT_FORMATS, parse_tour, parse_tsplib, read_exact_coordinates, read_tour, read_tsplib,
                     read_tsplib_coordinates)
from .writers import write_tour, write_tsplib

__all__ = ["TSPLIBInstance", "read_tsplib", "parse_tsplib", "read_tour", "parse_tour", "write_tsplib", "write_tour",
           "tsplib_distances", "known_optimum", "tsplib_instances", "EDGE_WEIGHT_FORMATS", "EDGE_WEIGHT_TYPES",
           "read_tsplib_coordinates", "read_exact_coordinates", "mtsp_known_values", "REFERENCE_OTHER_EVALUATION"]
