"""Grid-map readers on the real public maps, malformed files, rasterising and office generators."""

from __future__ import annotations

import numpy as np
import pytest

from instances import ParseError
from instances.grid_maps import (GridMap, office_map, parse_moving_ai_map_text, rasterize_free_space,
                                 read_grid_map, read_moving_ai_map, read_ros_map)


def test_every_moving_ai_map_reads_with_its_header_size(shared_instances):
    paths = sorted((shared_instances / "grid_maps").glob("*.map"))
    assert paths
    for p in paths:
        head = dict(line.split() for line in p.read_text().splitlines()[1:3])
        g = read_moving_ai_map(p)
        assert g.shape == (int(head["height"]), int(head["width"]))
        assert 0 < g.free_cells <= g.occupied.size  # empty-32-32 is all free


def test_scenario_lengths_are_8_connected_geodesics(shared_instances):
    """The .scen optimal lengths (√2 diagonals, no corner cutting) equal our Dijkstra distances."""
    from formulations.exploration.grid import free_space_graph, geodesic_distances

    g = read_moving_ai_map(shared_instances / "grid_maps" / "random-32-32-10.map")
    rows = [line.split("\t") for line in (shared_instances / "grid_maps" / "random-32-32-10-random-1.scen")
            .read_text().splitlines()[1:] if line.strip()]
    graph = free_space_graph(g.free)
    W = g.shape[1]
    checked = 0
    for row in rows[:: max(1, len(rows) // 40)]:
        sx, sy, gx, gy = (int(v) for v in row[4:8])
        d = geodesic_distances(graph, [sy * W + sx])[0, gy * W + gx]
        assert d == pytest.approx(float(row[8]), abs=1e-6)
        checked += 1
    assert checked >= 20


def test_ros_map_server_grid(shared_instances):
    g = read_ros_map(shared_instances / "occupancy_grid" / "turtlebot3_world" / "map.yaml")
    assert g.shape == (384, 384) and g.resolution == pytest.approx(0.05)
    assert g.origin == (-10.0, -10.0)
    assert g.unknown is not None and g.unknown.sum() > g.free_cells > 1000
    c = g.cropped()
    assert c.free_cells == g.free_cells and c.shape[0] < 150
    assert read_grid_map(shared_instances / "occupancy_grid" / "turtlebot3_world" / "map.yaml").free_cells == g.free_cells


@pytest.mark.parametrize("text, line, words", [
    ("type octile\nheight 2\nwidth 2\nmap\n..\n.x\n", 6, "unknown map character"),
    ("type octile\nheight 2\nwidth 3\nmap\n...\n..\n", 6, "width is 3"),
    ("type octile\nheight 3\nwidth 2\nmap\n..\n..\n", 6, "expected 3 map rows"),
    ("type octile\nheigth 2\nwidth 2\nmap\n..\n..\n", 2, "expected 'type'"),
    ("type octile\nheight two\nwidth 2\nmap\n..\n", 4, "not a positive integer"),
])
def test_malformed_moving_ai_map_names_file_and_line(tmp_path, text, line, words):
    p = tmp_path / "bad.map"
    p.write_text(text)
    with pytest.raises(ParseError) as e:
        read_moving_ai_map(p)
    assert e.value.line == line and words in str(e.value) and "bad.map" in str(e.value)


def test_malformed_ros_map(tmp_path):
    (tmp_path / "m.pgm").write_bytes(b"P6\n2 2\n255\n" + bytes(12))
    y = tmp_path / "m.yaml"
    y.write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    with pytest.raises(ParseError, match="not a PGM"):
        read_ros_map(y)
    y.write_text("image: m.pgm\nresolution: fine\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.2\n")
    with pytest.raises(ParseError, match=r"m.yaml:2: resolution"):
        read_ros_map(y)
    y.write_text("image: m.pgm\norigin: [0, 0, 0]\n")
    with pytest.raises(ParseError, match="missing key 'resolution'"):
        read_ros_map(y)
    (tmp_path / "m.pgm").write_bytes(b"P5\n2 2\n255\n" + bytes(3))
    y.write_text("image: m.pgm\nresolution: 0.05\norigin: [0, 0, 0]\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    with pytest.raises(ParseError, match="expected 4"):
        read_ros_map(y)
    (tmp_path / "m.pgm").write_bytes(b"P2\n2 2\n255\n0 255\n255 128\n")
    g = read_ros_map(y)
    assert g.occupied.astype(int).tolist() == [[1, 0], [0, 1]] and g.unknown.astype(int).tolist() == [[0, 0], [0, 1]]


def test_rasterize_polygon_map_free_area():
    from formulations.geometry.polygon_map import PolygonMap

    pm = PolygonMap.rectangle(10.0, 6.0, holes=[[(2, 2), (4, 2), (4, 4), (2, 4)]])
    g = rasterize_free_space(pm, 0.25)
    assert g.shape == (24, 40)
    assert g.free_cells * 0.25 ** 2 == pytest.approx(pm.area, rel=1e-9)


def test_rasterized_thesis_polygon_map(shared_instances):
    from formulations.geometry.polygon_map import PolygonMap

    path = next((shared_instances / "polygon_maps").glob("*.txt"), None)
    if path is None:
        pytest.skip("no polygon map text file")
    pm = PolygonMap.read(path)
    g = rasterize_free_space(pm, max(pm.bounds[2] - pm.bounds[0], pm.bounds[3] - pm.bounds[1]) / 120)
    assert g.free_cells * g.resolution ** 2 == pytest.approx(pm.area, rel=0.05)


def test_office_map_is_seeded_closed_and_connected():
    from scipy import ndimage

    a, b = office_map(3, 3, seed=5), office_map(3, 3, seed=5)
    assert np.array_equal(a.occupied, b.occupied)
    assert not np.array_equal(a.occupied, office_map(3, 3, seed=6).occupied)
    assert a.occupied[0].all() and a.occupied[-1].all() and a.occupied[:, 0].all() and a.occupied[:, -1].all()
    _, count = ndimage.label(a.free, structure=np.ones((3, 3)))
    assert count == 1
    with pytest.raises(ValueError, match="rooms_x"):
        office_map(0, 2)


def test_gridmap_validation():
    with pytest.raises(ValueError, match="resolution"):
        GridMap(np.zeros((2, 2)), resolution=0)
    with pytest.raises(ValueError, match="2-D"):
        GridMap(np.zeros(3))
    g = parse_moving_ai_map_text("type octile\nheight 1\nwidth 2\nmap\n.@\n")
    assert g.cell_of(0.5, 0.5) == (0, 0)


@pytest.mark.parametrize("kw, error", [({"rooms_x": 2.5}, TypeError), ({"room_size": True}, TypeError),
                                       ({"rooms_x": 10 ** 6, "rooms_y": 10 ** 6}, ValueError),
                                       ({"extra_doors": float("nan")}, ValueError)])
def test_office_map_refuses_bad_sizes(kw, error):
    with pytest.raises(error):
        office_map(**kw)
