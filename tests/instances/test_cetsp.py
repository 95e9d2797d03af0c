"""CETSP reader: texts, the shared Mennell instances, malformed input."""

import numpy as np
import pytest

from instances import ParseError
from instances.cetsp import cetsp_files, parse_cetsp, read_cetsp


def test_parse_with_and_without_radius():
    inst = parse_cetsp("0 0 0\n3 0 1\n3 4 1.5\n")
    assert inst.n == 2 and inst.depot.tolist() == [0, 0] and inst.radii.tolist() == [1.0, 1.5]
    assert parse_cetsp("1 1\n3 0\n5 5\n", radius=2).radii.tolist() == [2.0, 2.0]


@pytest.mark.parametrize("text, kw, match", [
    ("0 0\n1 1\n", {}, "radius="),
    ("0 0 0\n1 1 -1\n", {}, "negative"),
    ("0 0 0\n1 1\n", {}, "earlier lines"),
    ("0 0 0\n", {}, "at least one disk"),
    ("0 0 0\n1 x 1\n", {}, "expected"),
    ("0 0\n1 1\n", {"radius": 0.0}, "positive"),
])
def test_malformed_input(text, kw, match):
    with pytest.raises(ParseError, match=match):
        parse_cetsp(text, **kw)


def test_shared_files(shared_instances):
    files = cetsp_files()
    assert len(files) >= 20
    inst = read_cetsp(shared_instances / "cetsp" / "cetsp-2d-cities_radius" / "concentricCircles1.cetsp")
    assert inst.n == 16 and np.all(inst.radii == 3.0) and inst.depot.tolist() == [100.0, 100.0]
    plain = read_cetsp(shared_instances / "cetsp" / "cetsp-2d-cities" / "kroD100.cetsp", radius=1.0)
    assert plain.n == 99
    for f in cetsp_files("cetsp-2d-arbitrary_radius_problems")[:3]:
        assert read_cetsp(f).n > 50
