r"""The roadmap of thesis A5: a PRM whose vertices are the tetrahedron centroids.

Edges join face-adjacent tetrahedra and each centroid to its ``neighbours`` nearest centroids
within ``radius``; every edge is checked against the scene's triangles (vectorised exact
segment–triangle tests, :func:`~formulations.inspection3d.occlusion.segments_hit_mesh`) and kept
only when free.  Centroids outside the kept connected component are dropped and reported (A5:
"tetrahedra whose centroid is not connected are discarded").  Distances and shortest paths are
Dijkstra's (``scipy.sparse.csgraph``) on the edge lengths.

References
----------
A5 §III (PRM on tetrahedron centroids), digest_003.md §6; L. Kavraki, P. Švestka, J.-C. Latombe,
M. Overmars, "Probabilistic roadmaps for path planning in high-dimensional configuration spaces",
IEEE TRA 12(4), 1996.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.sparse as sp
from scipy.sparse.csgraph import connected_components, dijkstra
from scipy.spatial import cKDTree

from .occlusion import segments_hit_mesh
from .scene import Scene
from .tetra import TetMesh

__all__ = ["Roadmap", "build_roadmap"]


@dataclass(frozen=True, eq=False)
class Roadmap:
    """A roadmap on tetrahedron centroids.

    Attributes
    ----------
    positions : (N, 3) array
        Node coordinates (the centroids of the kept tetrahedra).
    tet_of_node : (N,) int
    node_of_tet : (n,) int
        The node of each tetrahedron, −1 for dropped ones.
    graph : scipy.sparse.csr_matrix
        Symmetric ``(N, N)`` edge lengths in metres.
    dropped : int array
        The tetrahedra whose centroid is not connected to the kept component.
    rejected_edges : int
        Candidate edges that crossed the mesh.
    """

    positions: np.ndarray
    tet_of_node: np.ndarray
    node_of_tet: np.ndarray
    graph: sp.csr_matrix
    dropped: np.ndarray
    rejected_edges: int

    @property
    def n_nodes(self) -> int:
        """Number of nodes."""
        return len(self.positions)

    @property
    def n_edges(self) -> int:
        """Number of (undirected) edges."""
        return self.graph.nnz // 2

    def distances(self, sources, min_only: bool = False, predecessors: bool = False):
        """Shortest-path lengths from ``sources`` (Dijkstra); see :func:`scipy.sparse.csgraph.dijkstra`."""
        return dijkstra(self.graph, directed=False, indices=sources, min_only=min_only,
                        return_predecessors=predecessors)

    def path(self, a: int, b: int) -> list[int]:
        """Node sequence of a shortest path from ``a`` to ``b``."""
        if a == b:
            return [int(a)]
        _, pred = dijkstra(self.graph, directed=False, indices=int(b), return_predecessors=True)
        return walk(pred, int(a))

    def tour_path(self, sequence, closed: bool = True) -> np.ndarray:
        """The roadmap nodes along shortest paths through ``sequence`` (returning to its first node
        when ``closed``)."""
        seq = [int(x) for x in sequence]
        if not seq:
            return np.zeros(0, int)
        if closed:
            seq = seq + [seq[0]]
        out = [seq[0]]
        for a, b in zip(seq[:-1], seq[1:]):
            out += self.path(a, b)[1:]
        return np.asarray(out, int)


def walk(pred: np.ndarray, node: int) -> list[int]:
    """Follow a predecessor array from ``node`` to the source (the source is last)."""
    out = [int(node)]
    while pred[out[-1]] >= 0:
        out.append(int(pred[out[-1]]))
    return out


def build_roadmap(mesh: TetMesh, scene: Scene, neighbours: int = 8, radius: float | None = None,
                  keep_tet: int | None = None) -> Roadmap:
    """Build the PRM on the centroids of ``mesh`` (see the module docstring).

    Parameters
    ----------
    neighbours : int
        Nearest centroids each node tries to connect to (besides its face neighbours).
    radius : float, optional
        Longest candidate edge (default twice the longest tetrahedron edge).
    keep_tet : int, optional
        Keep the component of this tetrahedron's centroid (e.g. the start's); default the largest.

    Examples
    --------
    >>> from formulations.inspection3d.scene import city_scene
    >>> from formulations.inspection3d.tetra import voxel_mesh
    >>> s = city_scene(size=(6, 6, 3), n_buildings=1, n_objects=1, seed=0)
    >>> r = build_roadmap(voxel_mesh(s, 1.0), s)
    >>> r.n_nodes, len(r.dropped), r.n_edges > r.n_nodes
    (612, 0, True)
    """
    if int(neighbours) < 0:
        raise ValueError(f"neighbours must be >= 0, got {neighbours!r}")
    cent = mesh.centroids
    n = mesh.n_tets
    e, f = np.nonzero(mesh.neighbours >= 0)
    pairs = [np.stack([e, mesh.neighbours[e, f]], 1)]
    if neighbours > 0 and n > 1:
        if radius is None:
            c = mesh.corners
            radius = 2.0 * float(np.linalg.norm(c[:, [0, 0, 0, 1, 1, 2]] - c[:, [1, 2, 3, 2, 3, 3]], axis=2).max())
        k = min(int(neighbours) + 1, n)
        dist, idx = mesh.centroid_tree().query(cent, k=k, distance_upper_bound=radius)
        src = np.repeat(np.arange(n), k)
        dst = idx.ravel()
        ok = (dst < n) & (dst != src)
        pairs.append(np.stack([src[ok], dst[ok]], 1))
    pairs = np.sort(np.concatenate(pairs), axis=1)
    key = np.sort(pairs[:, 0] * n + pairs[:, 1])
    key = key[np.concatenate([[True], key[1:] != key[:-1]])]
    pairs = np.stack([key // n, key % n], 1)
    p, q = cent[pairs[:, 0]], cent[pairs[:, 1]]
    tri = scene.triangle_points
    hit = segments_hit_mesh(p, q, tri, tree=cKDTree(tri.mean(1)))
    good = pairs[~hit]
    w = np.linalg.norm(cent[good[:, 0]] - cent[good[:, 1]], axis=1)
    g = sp.coo_matrix((np.concatenate([w, w]), (np.concatenate([good[:, 0], good[:, 1]]),
                                               np.concatenate([good[:, 1], good[:, 0]]))), shape=(n, n)).tocsr()
    _, label = connected_components(g, directed=False)
    if keep_tet is None:
        keep_label = int(np.bincount(label).argmax())
    else:
        keep_label = int(label[int(keep_tet)])
    kept = np.flatnonzero(label == keep_label)
    node_of_tet = np.full(n, -1, np.int64)
    node_of_tet[kept] = np.arange(len(kept))
    sub = g[kept][:, kept].tocsr()
    return Roadmap(cent[kept], kept, node_of_tet, sub, np.flatnonzero(label != keep_label), int(hit.sum()))
