"""Mesh files: OBJ read/write by our own code, other formats through the optional trimesh."""

import numpy as np
import pytest

from instances import ParseError
from instances.meshes import read_mesh, read_obj, write_mesh, write_obj


def test_obj_round_trip_keeps_order_objects_and_bounds(tmp_path):
    rng = np.random.default_rng(0)
    v = rng.random((10, 3))
    t = np.array([[0, 1, 2], [2, 3, 4], [4, 5, 6], [6, 7, 8], [8, 9, 0]])
    path = write_obj(tmp_path / "m.obj", v, t, objects=[1, 3], bounds=[[0, 0, 0], [1, 1, 1]])
    m = read_obj(path)
    assert np.array_equal(m.triangles, t)
    assert np.array_equal(m.vertices, v)          # repr() of floats round-trips exactly
    assert m.objects == [1, 3]
    assert m.bounds.tolist() == [[0, 0, 0], [1, 1, 1]]


def test_obj_polygons_are_fanned_and_negative_indices_work(tmp_path):
    p = tmp_path / "q.obj"
    p.write_text("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nf 1/1/1 2/2/2 3 4\ng object_roof\nf -1 -4 -3\n")
    m = read_obj(p)
    assert m.triangles.tolist() == [[0, 1, 2], [0, 2, 3], [4, 1, 2]]
    assert m.objects == [2]


@pytest.mark.parametrize("text, message", [
    ("v 0 0 0\nv 1 0 0\nf 1 2 3\n", "refers to no vertex"),
    ("v 0 0 x\n", "non-numeric"),
    ("v 0 0\n", "three coordinates"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\n", "at least three"),
    ("v 0 0 0\n", "no faces"),
    ("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 a 3\n", "not an integer"),
    ("# bounds 0 0 0 1 1\nv 0 0 0\n", "six numbers"),
])
def test_obj_errors_name_the_problem(tmp_path, text, message):
    p = tmp_path / "bad.obj"
    p.write_text(text)
    with pytest.raises(ParseError, match=message):
        read_obj(p)


def test_other_formats_through_trimesh(tmp_path):
    pytest.importorskip("trimesh", reason="trimesh (optional extra) is not installed")
    v = np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, 1]], float)
    t = np.array([[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]])
    for ext in ("stl", "ply"):
        path = write_mesh(tmp_path / f"tet.{ext}", v, t)
        m = read_mesh(path, objects=[3])
        assert m.objects == [3]
        tri = np.sort(m.vertices[m.triangles].reshape(len(m.triangles), -1), axis=0)
        assert np.allclose(tri, np.sort(v[t].reshape(len(t), -1), axis=0))
