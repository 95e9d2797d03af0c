"""The polygon-map readers: the thesis's text format (on the real potholes map) and JSON."""

from __future__ import annotations

import numpy as np
import pytest

from formulations.geometry.polygon_map import PolygonMap
from instances import ParseError
from instances.polygon_maps import parse_polygon_map_text, read_polygon_map, write_polygon_map


def test_potholes_matches_thesis_table_1(shared_instances):
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    # A1 Table 1: potholes 20 x 20 m, area 367 m^2, 23 holes (153 vertices; the file has 154)
    assert m.name == "potholes"
    assert m.bounds == (0.0, 0.0, 20.0, 20.0)
    assert m.n_holes == 23 and abs(m.area - 367) < 1
    assert abs(m.n_vertices - 153) <= 1


@pytest.mark.parametrize("suffix", [".txt", ".json"])
def test_round_trip(tmp_path, suffix, shared_instances):
    m = PolygonMap.read(shared_instances / "polygon_maps" / "potholes.txt")
    f = tmp_path / f"m{suffix}"
    write_polygon_map(m, f, scale=0.01)
    m2 = PolygonMap.read(f)
    assert m2.n_vertices == m.n_vertices and abs(m2.area - m.area) < 1e-9


@pytest.mark.parametrize("text,line,match", [
    ("[BORDER]\n0 0\n1 0\n1 x\n", 4, "expected numbers"),
    ("[BORDER]\n0 0\n1 0\n1 1 2\n", 4, "expected 'x y'"),
    ("[FOO]\n", 1, "unknown section"),
    ("0 0\n", 1, "before any section"),
    ("[SCALE]\n-1\n[BORDER]\n0 0\n1 0\n0 1\n", 2, "SCALE"),
    ("[BORDER]\n0 0\n1 0\n0 1\n[OBSTACLE]\n0.1 0.1\n0.2 0.1\n", 5, "obstacle 1 has 2 vertices"),
    ("[BORDER]\n0 0\n1 0\n0 1\n[BORDER]\n0 0\n1 0\n0 1\n", 5, "second"),
    ("[BORDER\n", 1, "malformed section"),
])
def test_parse_errors_name_file_and_line(tmp_path, text, line, match):
    f = tmp_path / "bad.txt"
    f.write_text(text)
    with pytest.raises(ParseError, match=match) as info:
        read_polygon_map(f)
    assert info.value.line == line and str(info.value).startswith(f"{f}:{line}:")


def test_missing_border(tmp_path):
    f = tmp_path / "empty.txt"
    f.write_text("[SCALE]\n1\n")
    with pytest.raises(ParseError, match="no \\[BORDER\\]"):
        read_polygon_map(f)


def test_bad_json(tmp_path):
    f = tmp_path / "m.json"
    f.write_text('{"border": [[0, 0]], \n "holes": [}')
    with pytest.raises(ParseError, match="invalid JSON") as info:
        read_polygon_map(f)
    assert info.value.line == 2


def test_self_intersecting_map_file(tmp_path):
    f = tmp_path / "bow.txt"
    f.write_text("[BORDER]\n0 0\n1 1\n1 0\n0 1\n")
    with pytest.raises(ValueError, match="border is not a simple polygon"):
        PolygonMap.read(f)


def test_scale_applied():
    d = parse_polygon_map_text("[SCALE]\n0.5\n[BORDER]\n0 0\n4 0\n4 4\n")
    assert d["border"][2] == [2.0, 2.0]


# ---- generators ---------------------------------------------------------------------------------
from instances.map_generators import corridors_map, random_obstacles_map, rooms_map, uniform_goals  # noqa: E402


@pytest.mark.parametrize("make", [lambda s: rooms_map(3, 2, seed=s), lambda s: corridors_map(corridors=4),
                                  lambda s: random_obstacles_map(obstacles=12, seed=s)])
def test_generated_maps_are_valid_connected_and_seeded(make):
    m = PolygonMap.from_dict(make(7))
    assert m.n_components == 1 and m.area > 0
    assert PolygonMap.from_dict(make(7)).to_dict() == m.to_dict()
    g = uniform_goals(m, 25, seed=1)
    assert m.contains(g).all() and np.array_equal(g, uniform_goals(m, 25, seed=1))


def test_rooms_need_doors():
    from formulations.geometry.visibility_graph import shortest_path

    m = PolygonMap.from_dict(rooms_map(1, 3, room_size=5, seed=0))
    L, path = shortest_path(m, (1, 2.5), (14, 2.5))
    assert np.isfinite(L) and L >= 13 and m.polyline_free(path)


@pytest.mark.parametrize("kw,match", [({"rows": 0}, "rows"), ({"door": 10}, "door")])
def test_bad_generator_input(kw, match):
    with pytest.raises(ValueError, match=match):
        rooms_map(**kw)


@pytest.mark.parametrize("make, error, match", [
    (lambda: rooms_map(rows=1.7), TypeError, "rows must be an integer"),
    (lambda: rooms_map(rows=True), TypeError, "rows must be an integer"),
    (lambda: rooms_map(rows=10 ** 7), ValueError, "rows = 10000000 must be in"),
    (lambda: rooms_map(400, 400), ValueError, "too large"),
    (lambda: rooms_map(room_size=float("inf")), ValueError, "room_size must be a positive finite"),
    (lambda: rooms_map(room_size=float("nan")), ValueError, "room_size"),
    (lambda: corridors_map(corridors=float("inf")), TypeError, "corridors must be an integer"),
    (lambda: random_obstacles_map(obstacles=10 ** 9), ValueError, "obstacles = 1000000000"),
    (lambda: random_obstacles_map(clearance=float("nan")), ValueError, "clearance"),
])
def test_generators_refuse_degenerate_sizes_at_once(make, error, match):
    with pytest.raises(error, match=match):
        make()
