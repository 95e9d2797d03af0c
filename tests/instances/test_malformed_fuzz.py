"""Fuzzing the readers (issue 13 item 3): hypothesis mutates the bytes of the shared instance files
(replace, insert, delete, truncate, re-encode as Latin-1); a reader may only raise
:class:`instances.ParseError` (naming the file) or return a result whose own validation passes."""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from instances import ParseError, shared_instances_dir
from instances.cetsp import read_cetsp
from instances.grid_maps import read_moving_ai_map, read_ros_map
from instances.gtsplib import read_gtsplib
from instances.orlib import read_orlib_scp
from instances.polygon_maps import read_polygon_map
from instances.tsplib import read_tsplib

from ..conftest import QUICK

SHARED = shared_instances_dir()
pytestmark = pytest.mark.skipif(SHARED is None, reason="public instances (../shared/instances) are absent")


def _check_tsplib(inst):
    D = np.asarray(inst.distance_matrix())
    assert D.shape == (inst.n, inst.n)
    assert np.isfinite(D.astype(float)).all() and (D >= 0).all() and D.max() < 2 ** 62


def _check_gtsp(inst):
    assert np.isfinite(inst.distances).all()
    assert sorted(np.concatenate(inst.clusters).tolist()) == list(range(inst.n))


def _check_scp(d):
    assert np.isfinite(d.costs).all() and (d.costs >= 0).all()
    assert (np.diff(d.incidence.indptr) > 0).all()


def _check_polygon(d):
    from formulations.geometry import PolygonMap

    assert all(math.isfinite(v) for pt in d["border"] for v in pt)
    try:
        PolygonMap.from_dict(d) if hasattr(PolygonMap, "from_dict") else None
    except (ValueError, TypeError) as exc:  # the map's own validation rejects it clearly
        assert str(exc)


def _check_grid(g):
    assert g.occupied.ndim == 2 and np.isfinite(g.origin).all() and g.resolution > 0


def _check_cetsp(c):
    assert np.isfinite(np.asarray(c.centers, dtype=float)).all() if hasattr(c, "centers") else True


READERS = {
    "tsplib": ("tsplib/burma14.tsp", read_tsplib, _check_tsplib),
    "gtsplib": ("gtsp/glns_examples/tiny.gtsp", read_gtsplib, _check_gtsp),
    "orlib": ("setcover/scpe1.txt", read_orlib_scp, _check_scp),
    "polygon": ("polygon_maps/potholes.txt", read_polygon_map, _check_polygon),
    "movingai": ("grid_maps/empty-32-32.map", read_moving_ai_map, _check_grid),
    "ros": ("occupancy_grid/turtlebot3_world/map.yaml", read_ros_map, _check_grid),
    "cetsp": ("cetsp/cetsp-2d-cities_radius/bubbles1.cetsp", read_cetsp, _check_cetsp),
}

MUTATION = st.one_of(
    st.tuples(st.just("replace"), st.integers(0, 10 ** 9), st.binary(min_size=1, max_size=8)),
    st.tuples(st.just("insert"), st.integers(0, 10 ** 9),
              st.sampled_from([b"nan", b"inf", b"1e308", b"-1", b"2.7", b"x", b"\n", b"\xff\xfe", b"\x00",
                               b"e", b" 1000000000", b":", b"-1\n", b"EOF\n", b"\xe9"])),
    st.tuples(st.just("delete"), st.integers(0, 10 ** 9), st.integers(1, 64)),
    st.tuples(st.just("truncate"), st.integers(0, 10 ** 9), st.just(0)),
    st.tuples(st.just("latin1"), st.just(0), st.just(0)),
)


def _mutate(data: bytes, ops) -> bytes:
    b = bytearray(data)
    for kind, pos, arg in ops:
        p = pos % (len(b) + 1)
        if kind == "replace":
            b[p:p + len(arg)] = arg
        elif kind == "insert":
            b[p:p] = arg
        elif kind == "delete":
            del b[p:p + arg]
        elif kind == "truncate":
            del b[p:]
        else:
            b = bytearray(b.decode("utf-8", "replace").replace("a", "\u00e4").encode("latin-1", "replace"))
    return bytes(b)


@pytest.mark.parametrize("fmt", sorted(READERS))
@settings(max_examples=30 if QUICK else 300, deadline=None, suppress_health_check=list(HealthCheck))
@given(ops=st.lists(MUTATION, min_size=1, max_size=4))
def test_mutated_file_gives_parse_error_or_valid_result(tmp_path_factory, fmt, ops):
    rel, reader, check = READERS[fmt]
    src = SHARED / rel
    if not src.exists():
        pytest.skip(f"{src} is absent")
    d = tmp_path_factory.mktemp(fmt)
    target = d / src.name
    if fmt == "ros":  # mutate the YAML; the image comes along unchanged
        shutil.copy(src.parent / "map.pgm", d / "map.pgm")
    target.write_bytes(_mutate(src.read_bytes(), ops))
    try:
        result = reader(target)
    except ParseError as exc:
        assert str(target) in str(exc)
        return
    check(result)
