"""The robot-planning models of the seed papers, as declarative models.

Every model is a frozen dataclass validated at construction, compiles to the forms of
:mod:`solvers`, registers the papers' own methods, and checks any answer with ``verify()``.

=========================  =====================================================  ===============
model                      problem                                                seed
=========================  =====================================================  ===============
:class:`KDisjointPaths`    k vertex-disjoint paths through windows (min-cost flow) 000 §4–§6
:class:`LandmarkSelection` landmark selection for path execution                  000
:class:`RobustLandmarkPlacement` robust landmark placement (linearised LQG)        001
:class:`SetCoverPlacement` landmark placement as set cover                         001 §V
:class:`MultiGoalTour`     multi-goal path planning among obstacles (TSP)          003 A1
:class:`TSPN`              TSP with neighbourhoods (disks, polygons; in maps)      003 A3/A4
:class:`WatchmanRoute`     watchman route with restricted visibility range         003 A2
:class:`MultiRobotAssignment` multi-robot goal assignment (mTSP)                   003 A10
:class:`ExplorationMission` exploration by one robot or a team (simulated)        003 A9/A10
:class:`Inspection3D`      3D multi-goal inspection with covering spaces           003 A5
:class:`RobotLocalization` localizing a robot with minimum travel (decision trees) 002
:class:`SurveillanceTour`  surveillance tour under SURFNav localisation uncertainty  003 A6–A8
=========================  =====================================================  ===============

Exploration (A9/A10) is the simulator :func:`explore`; the packages below this one are
:mod:`.common`, :mod:`.geometry`, :mod:`.som`, :mod:`.uncertainty`; :mod:`.app` is the command line.

Examples
--------
>>> import formulations as F
>>> F.KDisjointPaths.__name__
'KDisjointPaths'
>>> sorted(F.model_classes())[:3]
['ExplorationMission', 'Inspection3D', 'KDisjointPaths']
"""

from solvers import Model

from .common.polylines import closed_polyline, drop_repeats, polyline_length, samples_along
from .common.regions import Disk, is_convex, sample_region
from .common.validation import check_int
from .common.windows import Schedule, WindowIntervals, random_windows
from .disjoint_paths import DisjointPathsSolution, KDisjointPaths, VertexCut
from .exploration import (
    EXPLORATION_STRATEGIES,
    ExplorationMission,
    ExplorationRun,
    RangeSensor,
    Snapshot,
    explore,
    fix_assignment,
    free_space_graph,
    frontier_cells,
    frontier_components,
    frontier_representatives,
    geodesic_distances,
    greedy_assignment,
    hungarian_assignment,
    iterative_assignment,
    mtsp_routes,
    open_path_length,
    open_path_order,
    representative_count,
    smacof,
    two_rooms_grid,
)
from .geometry import (
    REFINEMENTS,
    ApproximatePaths,
    ConvexCoverSet,
    ConvexPartition,
    EuclideanPaths,
    MapPaths,
    MapStructures,
    PointPaths,
    PolygonMap,
    TriangleMesh,
    VisibilityGraph,
    border_samples,
    border_segments,
    convex_cover_set,
    covered_region,
    geodesic_distance_matrix,
    map_structures,
    path_arclength,
    path_points,
    random_scene,
    sampled_visibility,
    sensing_locations,
    shortest_path,
    snap_into_free_space,
    triangulate,
    validate_scene,
    visibility_polygon,
    window_intervals,
)
from .inspection3d import Inspection3D, InspectionPath, city_scene
from .inspection3d import Scene as InspectionScene
from .landmark_placement import (
    LandmarkSet,
    RobustLandmarkPlacement,
    RobustObjective,
    random_trajectory_scene,
    robust_subsets,
    surveillance_obstacles,
    surveillance_scene,
    sweeping_scene,
)
from .landmark_selection import (
    CombinationResult,
    CoverageGap,
    LandmarkSchedule,
    LandmarkSelection,
    bearing_dilution_of_precision,
    combination_shortest_path,
    paper_example,
    sweep_schedule,
)
from .localization import LocalizingDecisionTree, RobotLocalization, VerificationTour
from .multi_robot import SUBSET_DP_LIMIT, MultiRobotAssignment, TeamRoutes
from .multigoal import MultiGoalTour, MultiGoalTourSolution, UnreachableGoals
from .set_cover import SetCoverPlacement, SetCoverSolution, harmonic_number
from .som import coadaptive_net, inspection_som, sme
from .surveillance import (
    DADAPT_PARAMETERS,
    LandmarkMap,
    NoiseModel,
    ParetoFront,
    SurveillanceRoute,
    SurveillanceTour,
    closed_path_limit,
    pareto_front,
    replay,
)
from .tspn import TSPN, Stop, TouringResult, TSPNTour, a4_goals, a4_potholes_2a, random_regions_in_map, touring_points
from .uncertainty import (
    STATE_DIM,
    DifferentialDrive,
    HolonomicDrive,
    LinearizedNavigation,
    LQRController,
    MonteCarloResult,
    MPCController,
    RangeBearingSensor,
    Trajectory,
    check_spd,
    confidence_ellipse,
    conservative_observability,
    lqr_gains,
    monte_carlo,
    observability_radius,
    obstacle_union,
    random_goal_trajectory,
    surveillance_trajectory,
    sweeping_trajectory,
    visibility_matrix,
    wrap_angle,
)
from .watchman import WRP_SOM_PARAMETERS, WatchmanBound, WatchmanRoute, WatchmanTour

__all__ = [
    "check_int", "WindowIntervals", "Schedule", "random_windows", "closed_polyline", "drop_repeats",
    "polyline_length", "samples_along", "Disk", "is_convex", "sample_region", "MapPaths", "border_segments",
    "MapStructures", "border_samples", "map_structures", "snap_into_free_space", "ApproximatePaths",
    "ConvexCoverSet", "ConvexPartition", "EuclideanPaths", "PointPaths", "PolygonMap", "REFINEMENTS",
    "TriangleMesh", "VisibilityGraph", "convex_cover_set", "covered_region", "geodesic_distance_matrix",
    "path_arclength", "path_points", "random_scene", "sampled_visibility", "sensing_locations", "shortest_path",
    "triangulate", "validate_scene", "visibility_polygon", "window_intervals", "DifferentialDrive",
    "HolonomicDrive", "RangeBearingSensor", "Trajectory", "lqr_gains", "observability_radius",
    "visibility_matrix", "conservative_observability", "LinearizedNavigation", "sweeping_trajectory",
    "surveillance_trajectory", "random_goal_trajectory", "LQRController", "MPCController", "MonteCarloResult",
    "monte_carlo", "wrap_angle", "confidence_ellipse", "STATE_DIM", "check_spd", "obstacle_union", "sme",
    "coadaptive_net", "inspection_som", "KDisjointPaths", "DisjointPathsSolution", "VertexCut",
    "LandmarkSelection", "LandmarkSchedule", "CoverageGap", "bearing_dilution_of_precision", "paper_example",
    "sweep_schedule", "combination_shortest_path", "CombinationResult", "RobustLandmarkPlacement",
    "LandmarkSet", "sweeping_scene", "surveillance_scene", "surveillance_obstacles", "random_trajectory_scene",
    "robust_subsets", "RobustObjective", "SetCoverPlacement", "SetCoverSolution", "harmonic_number",
    "MultiGoalTour", "MultiGoalTourSolution", "UnreachableGoals", "TSPN", "TSPNTour", "a4_goals",
    "a4_potholes_2a", "random_regions_in_map", "Stop", "TouringResult", "touring_points", "WatchmanRoute",
    "WatchmanTour", "WatchmanBound", "WRP_SOM_PARAMETERS", "MultiRobotAssignment", "TeamRoutes",
    "SUBSET_DP_LIMIT", "explore", "ExplorationRun", "Snapshot", "EXPLORATION_STRATEGIES", "ExplorationMission",
    "two_rooms_grid", "RangeSensor", "frontier_cells", "frontier_components", "frontier_representatives",
    "representative_count", "free_space_graph", "geodesic_distances", "open_path_order", "open_path_length",
    "greedy_assignment", "iterative_assignment", "hungarian_assignment", "fix_assignment", "mtsp_routes",
    "smacof", "model_classes", "Inspection3D", "InspectionPath", "InspectionScene", "city_scene",
    "RobotLocalization", "LocalizingDecisionTree", "VerificationTour",
    "SurveillanceTour", "SurveillanceRoute", "NoiseModel", "LandmarkMap", "ParetoFront", "DADAPT_PARAMETERS",
    "closed_path_limit", "pareto_front", "replay",
]


def model_classes() -> dict[str, type]:
    """``{class name: class}`` of every model exported here."""
    return {name: obj for name, obj in globals().items()
            if isinstance(obj, type) and issubclass(obj, Model) and obj is not Model}
