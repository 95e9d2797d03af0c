"""3D inspection (thesis A5): scenes, tetrahedral meshes, covering spaces, roadmap — each checked by
independent geometry (exact segment tests from sampled points, brute-force covering sets)."""

import numpy as np
import pytest

from formulations.inspection3d import (Scene, build_roadmap, city_scene, covering_space, covering_spaces,
                                       tetgen_available, tetgen_mesh, voxel_mesh)
from formulations.inspection3d.occlusion import points_inside, segments_hit_mesh, sees_object
from formulations.inspection3d.scene import face_grid, tessellate


@pytest.fixture(scope="module")
def small():
    s = city_scene(size=(10, 10, 4), n_buildings=4, n_objects=5, seed=3)
    return s, voxel_mesh(s, 0.5)


# ---- scenes -----------------------------------------------------------------------------------
def test_city_scene_is_manifold_with_normals_into_free_space():
    s = city_scene(size=(16, 16, 5), n_buildings=6, n_objects=8, seed=4)
    c = s.triangle_points.mean(1)
    eps = 1e-3
    assert not points_inside(c + eps * s.normals, s.triangle_points).any()
    building = c[:, 2] > 1e-9                     # walls and roofs: behind them is the building
    assert points_inside((c - eps * s.normals)[building], s.triangle_points).all()
    assert len(s.objects) == 8 and all(s.triangle_points[o][:, 2].max() > 0 for o in s.objects)


def test_city_scene_is_seeded():
    a, b = city_scene(seed=5), city_scene(seed=5)
    assert np.array_equal(a.vertices, b.vertices) and a.objects == b.objects
    assert city_scene(seed=6).objects != a.objects


@pytest.mark.parametrize("kwargs, message", [
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 3]], objects=[0]), "outside 0..2"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [2, 0, 0]], triangles=[[0, 1, 2]], objects=[0]), "degenerate"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2], [1, 2, 0]], objects=[0]), "repeated"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1], [0, 0, -1]],
          triangles=[[0, 1, 2], [0, 1, 3], [0, 1, 4]], objects=[0]), "non-manifold"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]], objects=[1]), "not a face"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]], objects=[]), "at least one"),
    (dict(vertices=[[0, 0, np.nan], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]], objects=[0]), "NaN"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]], objects=[0],
          bounds=[[0, 0, 0], [1, 1, 0]]), "no volume"),
    (dict(vertices=[[0, 0, 0], [1, 0, 0], [0, 1, 0]], triangles=[[0, 1, 2]], objects=[0],
          bounds=[[0, 0, 0], [0.5, 1, 1]]), "outside the workspace"),
])
def test_scene_rejects_bad_input(kwargs, message):
    with pytest.raises(ValueError, match=message):
        Scene(**kwargs)


def test_tessellate_keeps_area_and_plane():
    v = np.array([[0, 0, 0], [3, 0, 0], [0, 3, 1.0]])
    v2, t2, new = tessellate(v, np.array([[0, 1, 2]]), 0, 1.0)
    tri = v2[t2[new]]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1).sum()
    assert np.isclose(area, 0.5 * np.linalg.norm(np.cross(v[1] - v[0], v[2] - v[0])))
    assert len(new) == 25                       # longest edge sqrt(19) m -> 5 pieces a side


def test_empty_free_space_is_an_error():
    tri = np.concatenate([face_grid(2, 1.0, (0, 2), (0, 2), +1)])        # a roof over the whole box
    verts, inv = np.unique(tri.reshape(-1, 3), axis=0, return_inverse=True)
    s = Scene(verts, inv.reshape(-1, 3), objects=[0], bounds=[[0, 0, 0], [2, 2, 1]])
    with pytest.raises(ValueError, match="free space is empty"):
        voxel_mesh(s, 0.5)


# ---- tetrahedral meshes -------------------------------------------------------------------------
def _free_volume(s):
    box = np.prod(s.bounds[1] - s.bounds[0])
    # buildings of city_scene: roofs are the triangles with an upward normal above the ground
    roof = (s.normals[:, 2] > 0.9) & (s.triangle_points[:, :, 2].min(1) > 0)
    tri = s.triangle_points[roof]
    area = 0.5 * np.linalg.norm(np.cross(tri[:, 1] - tri[:, 0], tri[:, 2] - tri[:, 0]), axis=1)
    return box - float((area * tri[:, 0, 2]).sum())


@pytest.mark.parametrize("h", [1.0, 0.5, (0.5, 0.5, 1.0)])
def test_voxel_mesh_fills_the_free_space_with_well_shaped_tetrahedra(small, h):
    s, _ = small
    m = voxel_mesh(s, h)
    assert np.isclose(m.volumes.sum(), _free_volume(s))
    assert m.quality().min() > 0.3
    assert not points_inside(m.centroids, s.triangle_points).any()
    # neighbours are symmetric
    e, f = np.nonzero(m.neighbours >= 0)
    assert all(e_ in m.neighbours[nb] for e_, nb in zip(e[:500], m.neighbours[e[:500], f[:500]]))
    # the locator finds the tetrahedron of random points inside tetrahedra
    rng = np.random.default_rng(0)
    tets = rng.integers(0, m.n_tets, 300)
    pts = np.einsum("kj,kjd->kd", rng.dirichlet(np.ones(4), 300), m.corners[tets])
    found = m.locate(pts)
    assert (found >= 0).all()
    assert (m.barycentric(pts, found) >= -1e-9).all()
    assert (m.locate(np.array([[-1.0, 0, 0], [2.5, 2.5, -0.5]])) == -1).all()


def test_tetgen_mesh_when_installed(small):
    if not tetgen_available():
        pytest.skip("tetgen (optional extra, AGPL) is not installed")
    s, _ = small
    m = tetgen_mesh(s, max_volume=0.2, voxel_size=1.0)
    assert np.isclose(m.volumes.sum(), _free_volume(s))
    assert m.quality().min() > 0.05                      # no slivers (min dihedral angle 10 degrees)
    assert not points_inside(m.centroids, s.triangle_points).any()
    cs = covering_spaces(m, s, 3.0)
    assert min(cs.sizes) > 0
    _assert_sound(m, s, cs, 3.0, per_object=40)


# ---- covering spaces ------------------------------------------------------------------------------
def _assert_sound(mesh, scene, cs, rho, per_object=80, seed=0):
    """Segments from sampled interior points of covering tetrahedra to sampled points of the object
    (its vertices and interior points) cross no other triangle; the exact view cone is clear too."""
    rng = np.random.default_rng(seed)
    tri = scene.triangle_points
    others = np.ones(len(tri), bool)
    for i, (tid, obj) in enumerate(zip(scene.objects, scene.object_points)):
        members = cs.members[i]
        pick = rng.choice(members, min(per_object, len(members)), replace=False)
        pts = np.einsum("kj,kjd->kd", rng.dirichlet(np.ones(4), len(pick)), mesh.corners[pick])
        targets = np.vstack([obj, rng.dirichlet(np.ones(3), 5) @ obj])
        p = np.repeat(pts, len(targets), 0)
        q = np.tile(targets, (len(pts), 1))
        q_short = q - 1e-6 * (q - p)                 # stop just before the object's surface
        others[:] = True
        others[tid] = False
        assert not segments_hit_mesh(p, q_short, tri[others]).any(), f"object {i}: a ray is blocked"
        assert np.linalg.norm(p - q, axis=1).max() <= rho + 1e-9
        for x in pts[:10]:
            assert sees_object(x, obj, tri, rho, exclude=[tid])


def test_covering_spaces_are_sound(small):
    s, m = small
    cs = covering_spaces(m, s, 3.0)
    assert min(cs.sizes) > 0
    _assert_sound(m, s, cs, 3.0)


def test_covering_space_against_brute_force(small):
    """Every covering tetrahedron is in the brute-force set (interior sample points that see the
    object by the exact cone test), and the under-approximation loses little on this scene."""
    s, m = small
    rho = 3.0
    tri = s.triangle_points
    cent = m.centroids
    lost = []
    rng = np.random.default_rng(1)
    for i, (tid, obj) in enumerate(zip(s.objects[:3], s.object_points[:3])):
        ours = covering_space(m, obj, rho, connected=False)
        in_range = np.flatnonzero(np.linalg.norm(m.corners[:, :, None] - obj[None, None], axis=3).max((1, 2)) <= rho)
        test = np.union1d(rng.choice(in_range, min(120, len(in_range)), replace=False),
                          rng.choice(ours, min(40, len(ours)), replace=False))
        samples = 0.9 * m.corners + 0.1 * cent[:, None]
        brute = np.array([e for e in test
                          if all(sees_object(x, obj, tri, rho, exclude=[tid]) for x in [cent[e], *samples[e]])])
        mine = np.intersect1d(ours, test)
        assert np.isin(mine, brute).all()
        lost.append(1 - np.isin(brute, ours).mean())
    assert max(lost) < 0.25, lost


def test_connected_growth_is_a_subset_and_table_matches(small):
    s, m = small
    cs = covering_spaces(m, s, 3.0)
    for i, obj in enumerate(s.object_points):
        loose = covering_space(m, obj, 3.0, connected=False)
        assert np.isin(cs.members[i], loose).all()
        assert cs.table[:, i].sum() == len(cs.members[i])
        assert all(cs.covers(int(e), i) for e in cs.members[i][:20])
        assert i in cs.covering(int(cs.members[i][0]))


def test_range_too_small_for_the_object_gives_an_empty_covering_space(small):
    s, m = small
    cs = covering_spaces(m, s, 0.9)            # unit triangles have a diagonal of 1.41 m
    assert cs.uncoverable() == list(range(len(s.objects)))
    with pytest.raises(ValueError, match="visibility_range"):
        covering_spaces(m, s, -1)


# ---- roadmap --------------------------------------------------------------------------------------
def test_roadmap_edges_are_free_and_unconnected_centroids_are_dropped():
    # a slab from the ground to the top of the box cuts the free space in two
    ny, nz = 6, 3
    slab = [face_grid(0, 2, (0, ny), (0, nz), -1), face_grid(0, 3, (0, ny), (0, nz), +1),
            face_grid(2, nz, (2, 3), (0, ny), +1), face_grid(1, 0, (2, 3), (0, nz), -1),
            face_grid(1, ny, (2, 3), (0, nz), +1)]
    ground = [face_grid(2, 0, (x, x + 1), (0, ny), +1) for x in range(10) if x != 2]
    tri = np.concatenate(slab + ground)
    verts, inv = np.unique(tri.reshape(-1, 3), axis=0, return_inverse=True)
    s = Scene(verts, inv.reshape(-1, 3), objects=[0], bounds=[[0, 0, 0], [10, ny, nz]])
    m = voxel_mesh(s, 1.0)
    r = build_roadmap(m, s, neighbours=60)
    assert len(r.dropped) == 6 * 2 * ny * nz               # the two voxel columns left of the slab
    assert r.n_nodes + len(r.dropped) == m.n_tets
    assert r.rejected_edges > 0
    i, j = r.graph.nonzero()
    assert not segments_hit_mesh(r.positions[i], r.positions[j], s.triangle_points).any()
    assert (r.positions[:, 0] > 3).all()
    keep_left = build_roadmap(m, s, neighbours=10, keep_tet=int(np.flatnonzero(m.centroids[:, 0] < 2)[0]))
    assert keep_left.n_nodes == 6 * 2 * ny * nz


def test_voxel_mesh_of_a_scene_off_the_grid_keeps_clear_of_it():
    """A tilted closed tetrahedron in the middle of the box: voxels it crosses are removed, so no
    tetrahedron edge meets the obstacle and the free volume is at most box minus obstacle."""
    v = np.array([[1.3, 1.2, 0.7], [3.6, 1.5, 1.1], [2.1, 3.7, 0.9], [2.4, 2.1, 2.8]])
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    s = Scene(v, t, objects=[3], bounds=[[0, 0, 0], [5, 5, 4]])
    vol = abs(np.linalg.det(v[1:] - v[0])) / 6
    for h in (0.5, 0.25):
        m = voxel_mesh(s, h)
        assert m.volumes.sum() <= 100 - vol + 1e-9
        assert m.volumes.sum() > 100 - vol - 60 * h ** 2        # only a shell around the obstacle is lost
        c = m.corners
        a, b = c[:, [0, 0, 0, 1, 1, 2]].reshape(-1, 3), c[:, [1, 2, 3, 2, 3, 3]].reshape(-1, 3)
        assert not segments_hit_mesh(a, b, s.triangle_points).any()
        assert not points_inside(m.centroids, s.triangle_points).any()
