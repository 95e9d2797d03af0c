"""Malformed files of every format (issue 13 item 3): each is a ParseError naming the file and the
line -- the probe's reproduction lines, one test each."""

from __future__ import annotations

import time

import pytest

from instances import ParseError
from instances.cetsp import read_cetsp
from instances.grid_maps import read_moving_ai_map, read_ros_map
from instances.gtsplib import read_gtsplib
from instances.orlib import read_orlib_scp
from instances.polygon_maps import read_polygon_map
from instances.tsplib import read_tsplib

TSP = "NAME : t\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EUC_2D\nNODE_COORD_SECTION\n1 0 0\n{row}\n3 2 2\nEOF\n"
GTSP = ("NAME : g\nTYPE : GTSP\nDIMENSION : {n}\nGTSP_SETS : {sets}\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
        "EDGE_WEIGHT_FORMAT : FULL_MATRIX\nEDGE_WEIGHT_SECTION\n0 1\n1 0\nGTSP_SET_SECTION\n1 1 -1\n2 2 -1\nEOF\n")


def _write(tmp_path, name, content):
    p = tmp_path / name
    p.write_bytes(content if isinstance(content, bytes) else content.encode())
    return p


def _raises(reader, path, line, match):
    with pytest.raises(ParseError, match=match) as err:
        reader(path)
    assert err.value.path == str(path) and err.value.line == line, (err.value.path, err.value.line, str(err.value))
    return err.value


@pytest.mark.parametrize("reader, name", [(read_tsplib, "a.tsp"), (read_gtsplib, "a.gtsp"),
                                          (read_orlib_scp, "a.txt"), (read_polygon_map, "a.txt"),
                                          (read_moving_ai_map, "a.map"), (read_cetsp, "a.cetsp")])
@pytest.mark.parametrize("content, line", [(b"NAME : x\nTYPE \xe9 : TSP\n", 2), (b"1 2\n\x00\x01\x02\n", 2),
                                           ("NAME : caf\u00e9\n".encode("latin-1"), 1)])
def test_binary_or_latin1_input_names_file_and_line(tmp_path, reader, name, content, line):
    p = _write(tmp_path, name, content)
    _raises(reader, p, line, "not UTF-8 text|binary data")


def test_orlib_cost_2e(tmp_path):
    p = _write(tmp_path, "scp.txt", "2 3\n 1 2e 3\n 2 1 2\n 1 3\n")
    _raises(read_orlib_scp, p, 2, r"column cost 2: expected a number, got '2e'")


def test_orlib_nan_cost(tmp_path):
    p = _write(tmp_path, "scp.txt", "2 3\n 1 nan 3\n 2 1 2\n 1 3\n")
    _raises(read_orlib_scp, p, 2, "must be finite")


def test_gtsplib_sets_not_an_integer(tmp_path):
    p = _write(tmp_path, "g.gtsp", GTSP.format(n=2, sets="x"))
    _raises(read_gtsplib, p, None, "GTSP_SETS = 'x' is not an integer")


def test_gtsplib_and_tsplib_huge_dimension_refused_at_once(tmp_path):
    p = _write(tmp_path, "g.gtsp", GTSP.format(n=10 ** 9, sets=2))
    t = time.perf_counter()
    _raises(read_gtsplib, p, None, "DIMENSION = 1000000000 must be in")
    q = _write(tmp_path, "t.tsp", TSP.format(row="2 1 1").replace("DIMENSION : 3", "DIMENSION : 1000000000"))
    _raises(read_tsplib, q, 3, "DIMENSION 1000000000 exceeds")
    assert time.perf_counter() - t < 5


@pytest.mark.parametrize("row, match", [("2 nan 0", "not finite"), ("2 inf 0", "not finite"),
                                        ("2 1e308 0", "larger than 1e\\+15"), ("2.7 1 0", "node id 2.7 is not an integer")])
def test_tsplib_bad_coordinates_and_ids(tmp_path, row, match):
    p = _write(tmp_path, "t.tsp", TSP.format(row=row))
    _raises(read_tsplib, p, 7, match)


def test_tsplib_explicit_nan_weight(tmp_path):
    text = ("NAME : e\nTYPE : TSP\nDIMENSION : 2\nEDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : FULL_MATRIX\n"
            "EDGE_WEIGHT_SECTION\n0 nan\n1 0\nEOF\n")
    with pytest.raises(ParseError, match="not finite"):
        read_tsplib(_write(tmp_path, "e.tsp", text))


def test_moving_ai_height_below_the_rows(tmp_path):
    rows = "\n".join(["." * 32] * 32)
    p = _write(tmp_path, "m.map", f"type octile\nheight 1\nwidth 32\nmap\n{rows}\n")
    _raises(read_moving_ai_map, p, 6, "more map rows than height = 1")


def _ros(tmp_path, origin="[-10.0, -10.0, 0.0]", occ="0.65", free="0.196"):
    (tmp_path / "map.pgm").write_bytes(b"P5\n2 2\n255\n" + bytes([0, 255, 255, 0]))
    return _write(tmp_path, "map.yaml", f"image: map.pgm\nresolution: 0.05\norigin: {origin}\nnegate: 0\n"
                                        f"occupied_thresh: {occ}\nfree_thresh: {free}\n")


def test_ros_origin_nan(tmp_path):
    _raises(read_ros_map, _ros(tmp_path, origin="[nan, nan, 0]"), 3, "origin .* is not finite")


@pytest.mark.parametrize("occ, free, line", [("1.5", "0.2", 5), ("0.65", "-0.1", 6), ("0.3", "0.6", 6)])
def test_ros_thresholds_outside_unit_interval(tmp_path, occ, free, line):
    _raises(read_ros_map, _ros(tmp_path, occ=occ, free=free), line, "thresh")


def test_ros_sound_file_reads(tmp_path):
    g = read_ros_map(_ros(tmp_path))
    assert g.shape == (2, 2) and g.origin == (-10.0, -10.0)


def test_polygon_map_nan_vertex(tmp_path):
    p = _write(tmp_path, "p.txt", "[BORDER]\n0 0\n10 0\nnan 10\n0 10\n")
    _raises(read_polygon_map, p, 4, "finite")
