"""GTSPLIB reader: toy texts, the shared GLNS example files, malformed input."""

import numpy as np
import pytest

from instances import ParseError
from instances.gtsplib import gtsplib_best_known, parse_gtsplib, read_gtsplib

TOY = """NAME : toy
TYPE : GTSP
DIMENSION : 4
GTSP_SETS : 2
EDGE_WEIGHT_TYPE : EUC_2D
NODE_COORD_SECTION
1 0 0
2 3 4
3 6 0
4 0 9.6
GTSP_SET_SECTION
1 1 2 -1
2 3
4 -1
EOF
"""


def test_toy_euc_2d_rounds_like_tsplib_and_sets_may_span_lines():
    inst = parse_gtsplib(TOY)
    assert inst.n == 4 and [c.tolist() for c in inst.clusters] == [[0, 1], [2, 3]]
    assert inst.distances[0, 1] == 5.0
    assert inst.distances[0, 3] == 10.0  # nint(9.6)
    assert np.all(np.diag(inst.distances) == 0)


def test_explicit_upper_diag_row():
    text = ("NAME : t\nTYPE : GTSP\nDIMENSION : 3\nGTSP_SETS : 2\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
            "EDGE_WEIGHT_FORMAT : UPPER_DIAG_ROW\nEDGE_WEIGHT_SECTION\n0 1 2\n0 3\n0\n"
            "GTSP_SET_SECTION:\n1 1 -1\n2 2 3 -1\nEOF\n")
    d = parse_gtsplib(text).distances
    assert d.tolist() == [[0, 1, 2], [1, 0, 3], [2, 3, 0]]


def test_glns_matrix_format():
    inst = parse_gtsplib("N: 4\nM: 2\n1 1 2\n2 3 4\n0 1 2 3\n1 0 4 5\n2 4 0 6\n3 5 6 0\n")
    assert inst.n == 4 and [c.tolist() for c in inst.clusters] == [[0, 1], [2, 3]]
    assert inst.distances[1, 3] == 5


@pytest.mark.parametrize("bad, match", [
    (TOY.replace("GTSP_SETS : 2", "GTSP_SETS : 3"), "GTSP_SETS"),
    (TOY.replace("2 3\n4 -1", "2 3 -1"), "partition"),
    (TOY.replace("EUC_2D", "GEOM"), "EDGE_WEIGHT_TYPE"),
    (TOY.replace("3 6 0", "3 six 0"), "expected numbers"),
    (TOY.replace("4 -1\n", "4\n"), "closed by -1"),
])
def test_malformed_files_raise_parse_error(bad, match):
    with pytest.raises(ParseError, match=match):
        parse_gtsplib(bad)


def test_shared_glns_examples(shared_instances):
    folder = shared_instances / "gtsp" / "glns_examples"
    tiny = read_gtsplib(folder / "tiny.gtsp")
    assert tiny.n == 6 and len(tiny.clusters) == 3
    rat = read_gtsplib(folder / "39rat195.gtsp")
    assert rat.name == "39rat195" and rat.n == 195 and len(rat.clusters) == 39
    assert rat.coordinates.shape == (195, 2)
    test = read_gtsplib(folder / "test.gtsp")
    assert test.n == 266 and not np.allclose(test.distances, test.distances.T)
    bks = gtsplib_best_known()
    assert bks["39rat195"] == 854 and bks["107si535"] == 13502
