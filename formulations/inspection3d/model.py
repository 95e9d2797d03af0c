r"""3D multi-goal inspection planning with covering spaces (thesis A5): :class:`Inspection3D`.

An aerial robot with an omnidirectional camera of range ``ρ`` must see every object triangle of a
3D scene.  The free space is cut into tetrahedra (:mod:`.tetra`), their centroids form a roadmap
(:mod:`.roadmap`), and each object ``m`` has a covering space ``C_m`` of tetrahedra from which all
of ``m`` is seen (:mod:`.covering`).  The problem is the shortest closed path on the roadmap that
enters a covering space of every object:

.. math:: \min_{I = (v_1, \dots, v_k = v_1)} \sum_i |v_i v_{i+1}| \quad\text{s.t.}\quad
          \forall m \in M\; \exists i: v_i \in C_m,

i.e. a **covering tour** (one node of each group; the groups are the covering spaces on the roadmap
and may overlap) on the roadmap's shortest-path distances.

Methods
-------
``"graph-som"``
    The self-organising map of Yamakawa et al. on the roadmap graph as A5 uses it
    (:func:`~formulations.inspection3d.graph_som.graph_som`).
``"highs-cover"``, ``"cover-local"``
    The covering tour form :class:`solvers.CoveringTourProblem` (exact branch-and-cut on HiGHS, local
    search), compiled here with the roadmap distances between the covering nodes.

``covering_samples`` (nodes kept per covering space, farthest-point sampling; ``None`` keeps all)
defines the groups for every method alike, so the exact tour is the optimum of the same problem the
SOM solves (A5 allows sampling a few tetrahedra of each covering space).

Examples
--------
>>> from formulations.inspection3d.scene import city_scene
>>> s = city_scene(size=(8, 8, 3), n_buildings=2, n_objects=3, seed=0)
>>> p = Inspection3D(s, visibility_range=2.5, covering_samples=4)
>>> r = p.solve("highs-cover")
>>> r.status.name, r.verdict.feasible
('OPTIMAL', True)
>>> som = p.solve("graph-som", seed=0)
>>> som.verdict.feasible, som.objective >= r.objective - 1e-9
(True, True)

References
----------
A5 §II–§IV (digest_003.md §6); H. Yamakawa, et al., graph-input SOM for the TSP on graphs (cited
in A5); M. Gendreau, G. Laporte, F. Semet, "The covering tour problem", Oper. Res. 45(4), 1997.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from solvers import Model, Result, Status, Verdict, method
from solvers.forms import CoveringTourProblem

from . import graph_som
from .covering import CoveringSpaces, covering_spaces
from .occlusion import points_inside, sees_object, segments_hit_mesh
from .roadmap import Roadmap, build_roadmap
from .scene import Scene
from .solution import InspectionPath
from .tetra import TetMesh, tetgen_mesh, voxel_mesh

__all__ = ["Inspection3D", "farthest_point_sample"]


def farthest_point_sample(points: np.ndarray, k: int) -> np.ndarray:
    """Indices of ``k`` points spread by farthest-point sampling (deterministic, starting from the
    point nearest the mean).

    Examples
    --------
    >>> farthest_point_sample(np.array([[0, 0, 0], [1, 0, 0], [5, 0, 0], [6, 0, 0.]]), 2).tolist()
    [1, 3]
    """
    pts = np.asarray(points, float)
    if k >= len(pts):
        return np.arange(len(pts))
    chosen = [int(np.argmin(np.linalg.norm(pts - pts.mean(0), axis=1)))]
    d = np.linalg.norm(pts - pts[chosen[0]], axis=1)
    for _ in range(k - 1):
        nxt = int(np.argmax(d))
        chosen.append(nxt)
        d = np.minimum(d, np.linalg.norm(pts - pts[nxt], axis=1))
    return np.sort(np.array(chosen))


def _number(name, value):
    if isinstance(value, bool) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise TypeError(f"{name} must be a number, got {value!r}")
    return float(value)


@dataclass(frozen=True, eq=False)
class Inspection3D(Model):
    r"""Shortest closed roadmap path that sees every object triangle of a 3D scene (thesis A5).

    Parameters
    ----------
    scene : Scene
    visibility_range : float
        The camera range ``ρ`` > 0 in metres.
    start : (x, y, z), optional
        A point of the free space; the path starts and ends at the roadmap node of the tetrahedron
        that contains it (its centroid).
    voxel_size : float or (3,) floats
        Voxel size of the tetrahedral mesh (:func:`~formulations.inspection3d.tetra.voxel_mesh`).
    mesher : {"voxel", "tetgen"}
        ``"tetgen"`` uses the optional ``tetgen`` package (AGPL) with ``tetgen_max_volume``.
    neighbours : int
        Nearest centroids each roadmap node tries to connect to.
    covering_samples : int, optional
        Nodes kept per covering space (the groups of every method); None keeps all.

    Raises
    ------
    TypeError
        ``scene`` is not a Scene; a non-numeric range, voxel size or count.
    ValueError
        ``visibility_range`` ≤ 0, NaN or infinite; ``start`` not a finite point of the free space;
        an unknown mesher; ``neighbours`` < 0; ``covering_samples`` < 1.

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> Inspection3D(s, visibility_range=0)
    Traceback (most recent call last):
    ...
    ValueError: visibility_range must be a positive finite number of metres, got 0
    >>> Inspection3D(s, 2.0, start=(2.5, 2.5, 0.5))
    Traceback (most recent call last):
    ...
    ValueError: start = (2.5, 2.5, 0.5) is inside an obstacle

    References
    ----------
    A5 §II (the problem), digest_003.md §6.
    """

    scene: Scene
    visibility_range: float
    start: tuple | None = None
    voxel_size: object = 1.0
    mesher: str = "voxel"
    tetgen_max_volume: float | None = None
    neighbours: int = 8
    covering_samples: int | None = None
    _cache: dict = field(default_factory=dict, init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        if not isinstance(self.scene, Scene):
            raise TypeError(f"scene must be a Scene, got {type(self.scene).__name__}")
        rho = _number("visibility_range", self.visibility_range)
        if not (math.isfinite(rho) and rho > 0):
            raise ValueError(f"visibility_range must be a positive finite number of metres, got {self.visibility_range!r}")
        object.__setattr__(self, "visibility_range", rho)
        h = np.broadcast_to(np.asarray(self.voxel_size, dtype=object), (3,))
        h = np.array([_number("voxel_size", x) for x in h])
        if not (np.isfinite(h).all() and (h > 0).all()):
            raise ValueError(f"voxel_size must be positive, got {self.voxel_size!r}")
        object.__setattr__(self, "voxel_size", tuple(float(x) for x in h))
        if self.mesher not in ("voxel", "tetgen"):
            raise ValueError(f"mesher must be 'voxel' or 'tetgen', got {self.mesher!r}")
        if self.mesher == "tetgen":
            v = self.tetgen_max_volume
            if v is None or not _number("tetgen_max_volume", v) > 0:
                raise ValueError(f"tetgen_max_volume must be a positive volume with mesher='tetgen', got {v!r}")
        if isinstance(self.neighbours, bool) or not isinstance(self.neighbours, (int, np.integer)) or self.neighbours < 0:
            raise ValueError(f"neighbours must be an integer >= 0, got {self.neighbours!r}")
        k = self.covering_samples
        if k is not None and (isinstance(k, bool) or not isinstance(k, (int, np.integer)) or k < 1):
            raise ValueError(f"covering_samples must be None or an integer >= 1, got {k!r}")
        if self.start is not None:
            try:
                s = np.asarray(self.start, dtype=float)
            except (TypeError, ValueError):
                raise TypeError(f"start must be an (x, y, z) point, got {self.start!r}") from None
            if s.shape != (3,) or not np.isfinite(s).all():
                raise ValueError(f"start = {self.start!r} is not a finite (x, y, z) point")
            lo, hi = self.scene.bounds
            if (s <= lo).any() or (s >= hi).any():
                raise ValueError(f"start = {tuple(s.tolist())} is outside the workspace box {self.scene.bounds.tolist()}")
            if points_inside(s[None], self.scene.triangle_points)[0]:
                raise ValueError(f"start = {tuple(s.tolist())} is inside an obstacle")
            object.__setattr__(self, "start", tuple(float(x) for x in s))

    # ---- the pipeline (computed once, cached) -----------------------------------------------
    def _cached(self, key, make):
        if key not in self._cache:
            self._cache[key] = make()
        return self._cache[key]

    @property
    def mesh(self) -> TetMesh:
        """The tetrahedral mesh of the free space."""
        if self.mesher == "tetgen":
            return self._cached("mesh", lambda: tetgen_mesh(self.scene, self.tetgen_max_volume, self.voxel_size))
        return self._cached("mesh", lambda: voxel_mesh(self.scene, self.voxel_size))

    @property
    def start_tet(self) -> int | None:
        """The tetrahedron containing ``start`` (None without a start)."""
        if self.start is None:
            return None
        tet = int(self.mesh.locate(np.array([self.start]))[0])
        if tet < 0:
            raise ValueError(f"start = {self.start} lies in no tetrahedron of the free-space mesh")
        return tet

    @property
    def roadmap(self) -> Roadmap:
        """The PRM on the centroids (the start's component when there is a start)."""
        return self._cached("roadmap", lambda: build_roadmap(self.mesh, self.scene, self.neighbours,
                                                             keep_tet=self.start_tet))

    @property
    def covering(self) -> CoveringSpaces:
        """The covering spaces of the objects on :attr:`mesh`."""
        return self._cached("covering", lambda: covering_spaces(self.mesh, self.scene, self.visibility_range))

    @property
    def start_node(self) -> int | None:
        """The roadmap node of ``start``."""
        return None if self.start is None else int(self.roadmap.node_of_tet[self.start_tet])

    def groups(self) -> list[np.ndarray]:
        """Roadmap nodes of each covering space (dropped tetrahedra removed, then
        ``covering_samples`` of them by farthest-point sampling)."""
        def make():
            r = self.roadmap
            out = []
            for members in self.covering.members:
                nodes = r.node_of_tet[members]
                nodes = nodes[nodes >= 0]
                if self.covering_samples is not None and len(nodes) > self.covering_samples:
                    nodes = nodes[farthest_point_sample(r.positions[nodes], self.covering_samples)]
                out.append(np.sort(nodes))
            return out
        return self._cached("groups", make)

    def uncoverable(self) -> list[int]:
        """Objects whose covering space has no roadmap node (no path can be proven to see them)."""
        return [i for i, g in enumerate(self.groups()) if len(g) == 0]

    def presolve(self):
        """INFEASIBLE (certificate: the objects) when a covering space is empty on the roadmap."""
        bad = self.uncoverable()
        if bad:
            return Result(Status.INFEASIBLE, certificate=bad, termination="infeasible",
                          message=f"objects {bad} have no covering tetrahedron on the roadmap "
                                  f"(none sees them whole within ρ = {self.visibility_range:g} m)")
        return None

    def path_solution(self, nodes) -> InspectionPath:
        """The :class:`InspectionPath` along roadmap shortest paths through ``nodes`` (closed)."""
        seq = [int(x) for x in nodes]
        if self.start_node is not None:
            if self.start_node in seq:
                i = seq.index(self.start_node)
                seq = seq[i:] + seq[:i]
            else:
                seq = [self.start_node] + seq
        full = self.roadmap.tour_path(seq) if len(seq) > 1 else np.asarray(seq, int)
        return InspectionPath(self.roadmap.positions[full], full, self.scene, self.visibility_range)

    # ---- verification ------------------------------------------------------------------------
    def verify(self, solution: InspectionPath) -> Verdict:
        """Check a path independently of the roadmap and of the covering-space tables.

        * the polyline is a finite ``(k, 3)`` array, closed (first point = last point), starting at
          the start node's point when there is a start;
        * every point is inside the workspace box and outside the obstacles (ray parity), and no
          segment meets a mesh triangle (exact segment–triangle tests; touching counts as a hit);
        * every object is seen whole within ``ρ`` from some point of the polyline, by the exact view
          cone test (:func:`~formulations.inspection3d.occlusion.sees_object`).

        The objective is the polyline's length.
        """
        pts = np.asarray(getattr(solution, "points", np.empty((0, 3))), dtype=float)
        if pts.ndim != 2 or pts.shape[1:] != (3,) or len(pts) == 0:
            return Verdict(False, None, (f"points must be a non-empty (k, 3) array, got shape {pts.shape}",))
        if not np.isfinite(pts).all():
            return Verdict(False, None, ("a path point is not finite",))
        length = float(np.linalg.norm(np.diff(pts, axis=0), axis=1).sum())
        tol = 1e-9 * self.scene.scale
        viol = []
        if len(pts) > 1 and not np.allclose(pts[0], pts[-1], atol=tol, rtol=0):
            viol.append(f"the path is not closed (starts at {pts[0].tolist()}, ends at {pts[-1].tolist()})")
        if self.start is not None:
            s = self.roadmap.positions[self.start_node]
            if not np.allclose(pts[0], s, atol=tol, rtol=0):
                viol.append(f"the path must start at the start node {s.tolist()}, starts at {pts[0].tolist()}")
        lo, hi = self.scene.bounds
        outside = ((pts < lo - tol) | (pts > hi + tol)).any(1)
        if outside.any():
            viol.append(f"path point {int(np.flatnonzero(outside)[0])} is outside the workspace box")
        tri = self.scene.triangle_points
        inside = points_inside(pts, tri)
        if inside.any():
            viol.append(f"path point {int(np.flatnonzero(inside)[0])} is inside an obstacle")
        if len(pts) > 1:
            hit = segments_hit_mesh(pts[:-1], pts[1:], tri)
            if hit.any():
                viol.append(f"{int(hit.sum())} path segment(s) cross the mesh, the first is segment {int(np.flatnonzero(hit)[0])}")
        uniq = np.unique(np.round(pts, 12), axis=0)
        seen = np.zeros(len(self.scene.objects), bool)
        for i, (tid, obj) in enumerate(zip(self.scene.objects, self.scene.object_points)):
            near = np.linalg.norm(uniq[:, None] - obj[None], axis=2).max(1) <= self.visibility_range
            for p in uniq[near]:
                if sees_object(p, obj, tri, self.visibility_range, exclude=[tid], tol=tol):
                    seen[i] = True
                    break
        solution.seen = seen
        if not seen.all():
            viol.append(f"objects {np.flatnonzero(~seen).tolist()} are not seen whole from any path point")
        return Verdict(not viol, length, tuple(viol))

    # ---- the model contract --------------------------------------------------------------------
    def forms(self):
        """The covering tour form."""
        return (CoveringTourProblem,)

    def compile(self, form):
        """Compile to :class:`~solvers.forms.CoveringTourProblem`: the nodes are the union of the
        groups (and the start node, the depot), the distances the roadmap's shortest-path lengths
        between them (one Dijkstra per node); ``decode`` expands a node order into the roadmap path.
        """
        if form is not CoveringTourProblem:
            raise TypeError(f"Inspection3D compiles to CoveringTourProblem only, not {getattr(form, '__name__', form)!r}")
        groups = self.groups()
        if any(len(g) == 0 for g in groups):
            raise ValueError(f"objects {self.uncoverable()} have an empty covering space")
        nodes = np.unique(np.concatenate(groups + ([np.array([self.start_node])] if self.start is not None else [])))
        dist = self.roadmap.distances(nodes)[:, nodes]
        dist = 0.5 * (dist + dist.T)
        pos = {int(v): i for i, v in enumerate(nodes)}
        ir = CoveringTourProblem(dist, groups=[[pos[int(v)] for v in g] for g in groups],
                                 depot=None if self.start is None else pos[self.start_node])
        return ir, _Decoder(self, nodes)

    _graph_som = method("graph-som", kind="heuristic")(graph_som.method_graph_som)


class _Decoder:
    """Picklable decode: a node order of the compiled form -> :class:`InspectionPath`."""

    def __init__(self, model: Inspection3D, nodes: np.ndarray):
        self.model = model
        self.nodes = nodes

    def __call__(self, order) -> InspectionPath:
        return self.model.path_solution(self.nodes[np.asarray(list(order), int)])
