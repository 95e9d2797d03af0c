"""Geometry for the planning models: polygon maps, visibility, shortest paths among obstacles, meshes,
approximate shortest paths between moving points, window intervals along paths.

* :mod:`.polygon_map` — polygon maps (free space with holes); :mod:`.visibility_graph` — exact shortest
  paths among obstacles; :mod:`.partition` — convex partitions, sensing locations and approximate paths;
* :mod:`.mesh` — constrained triangulation, convex cover sets, visibility polygons;
* :mod:`.map_paths`, :mod:`.structures` — the path oracle and the per-map structures of the SOMs;
* :mod:`.windows` — visibility windows of landmarks along a path.
"""

from .map_paths import MapPaths, border_segments
from .mesh import ConvexCoverSet, TriangleMesh, convex_cover_set, covered_region, triangulate, visibility_polygon
from .partition import REFINEMENTS, ApproximatePaths, ConvexPartition, EuclideanPaths, sensing_locations
from .polygon_map import PolygonMap
from .polygon_spt import ShortestPathTree, shortest_path_tree
from .structures import MapStructures, border_samples, map_structures, snap_into_free_space
from .visibility_graph import PointPaths, VisibilityGraph, geodesic_distance_matrix, shortest_path
from .windows import path_arclength, path_points, random_scene, sampled_visibility, validate_scene, window_intervals

__all__ = [
    "ShortestPathTree", "shortest_path_tree", "MapPaths", "border_segments", "MapStructures",
    "border_samples", "map_structures", "snap_into_free_space", "ApproximatePaths", "ConvexCoverSet",
    "ConvexPartition", "EuclideanPaths", "PointPaths", "PolygonMap", "REFINEMENTS", "TriangleMesh",
    "VisibilityGraph", "convex_cover_set", "covered_region", "geodesic_distance_matrix", "path_arclength",
    "path_points", "random_scene", "sampled_visibility", "sensing_locations", "shortest_path",
    "triangulate", "validate_scene", "visibility_polygon", "window_intervals",
]
