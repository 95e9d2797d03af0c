"""TSPLIB reader and writer: every shared file parses, every .opt.tour recomputes to its optimum,
every EDGE_WEIGHT_FORMAT round-trips, malformed files name file and line, small optima are proven."""

from __future__ import annotations

import numpy as np
import pytest

from instances import ParseError
from instances.tsplib import (EDGE_WEIGHT_FORMATS, parse_tour, parse_tsplib, read_tour, read_tsplib,
                              tsplib_distances, tsplib_instances, write_tour, write_tsplib)
from solvers import Status, solve
from tests.conftest import QUICK


def test_every_shared_file_parses_and_every_opt_tour_recomputes(shared_instances):
    files = tsplib_instances(folder=shared_instances / "tsplib")
    assert len(files) == 80
    checked = 0
    for p in files:
        inst = read_tsplib(p)
        d = inst.distance_matrix()
        assert d.shape == (inst.n, inst.n) and (d >= 0).all() and np.array_equal(d, d.T), p.name
        assert (np.diag(d) == 0).all()
        if p.stem != "dsj1000":
            assert inst.known_optimum is not None, p.name
        tour = p.with_name(p.stem + ".opt.tour")
        if tour.exists():
            order = read_tour(tour, inst.n)
            assert inst.tour_length(order) == inst.optimal_tour_length == inst.known_optimum, p.name
            checked += 1
    assert checked == len(list((shared_instances / "tsplib").glob("*.opt.tour")))


def test_traps_fixed_edges_and_dsj1000(shared_instances):
    hp = read_tsplib(shared_instances / "tsplib" / "linhp318.tsp")
    assert hp.fixed_edges == ((0, 213),) and hp.known_optimum == 41345
    assert hp.optimal_tour_length == 41345 + 3869  # the reference is the path, without the fixed edge
    assert hp.to_tour_problem().fixed_edges == ((0, 213),)
    assert read_tsplib(shared_instances / "tsplib" / "lin318.tsp").known_optimum == 42029
    ceil = read_tsplib(shared_instances / "tsplib" / "dsj1000ceil.tsp")
    assert ceil.edge_weight_type == "CEIL_2D" and ceil.known_optimum == 18660188
    # the shared dsj1000.tsp declares CEIL_2D, but its reference optimum is for EUC_2D
    assert read_tsplib(shared_instances / "tsplib" / "dsj1000.tsp").known_optimum is None


def test_d657_half_integer_distances_follow_double_precision(shared_instances):
    """d657 (one decimal per coordinate) has pairs exactly a half-integer apart; the reader rounds them as
    IEEE double precision gives them (Concorde's evaluation), not as exact arithmetic would: 89 of the 408
    come out one lower.  That is why its TSPLIB value is listed as one of another evaluation."""
    from instances.tsplib import REFERENCE_OTHER_EVALUATION, read_exact_coordinates

    path = shared_instances / "tsplib" / "d657.tsp"
    inst = read_tsplib(path)
    xy10, scale = read_exact_coordinates(path)
    assert scale == 10 and np.allclose(xy10 / 10, inst.coordinates)
    S = ((xy10[:, None] - xy10[None]) ** 2).sum(-1)  # 100 d^2, exact
    iu = np.triu_indices(inst.n, 1)
    s = S[iu]
    m = np.rint(np.sqrt(s / 25.0)).astype(np.int64)  # d = m / 2 exactly when 25 m^2 = S with m odd
    half = (25 * m * m == s) & (m % 2 == 1)
    exact = (m[half] + 1) // 2  # nint rounds a half up
    ours = inst.distance_matrix()[iu][half]
    assert half.sum() == 408
    assert int((ours == exact - 1).sum()) == 89 and bool(np.all((ours == exact) | (ours == exact - 1)))
    assert inst.distance_matrix()[18, 27] == 190  # 152.4^2 + 114.3^2 = 190.5^2
    assert "d657" in REFERENCE_OTHER_EVALUATION and inst.known_optimum == 48912


def test_distance_functions_by_hand():
    c = np.array([[0.0, 0.0], [3.0, 4.5]])
    assert tsplib_distances(c, "EUC_2D")[0, 1] == 5  # sqrt(29.25) = 5.408 -> 5
    assert tsplib_distances(c, "CEIL_2D")[0, 1] == 6
    assert tsplib_distances(c, "MAN_2D")[0, 1] == 8  # nint(7.5)
    assert tsplib_distances(c, "MAX_2D")[0, 1] == 5  # max(3, nint(4.5) = 5)
    assert tsplib_distances(c, "ATT")[0, 1] == 2  # sqrt(2.925) = 1.71 -> nint 2, not < r
    # GEO: degrees truncated, minutes scaled by 5/3 (16.47 is 16 deg 47 min); one point to itself is 0,
    # two points one degree of latitude apart on a meridian are int(RRR * pi/180 * (1 / 1) + 1) apart
    g = np.array([[10.0, 20.0], [11.0, 20.0]])
    assert tsplib_distances(g, "GEO")[0, 1] == int(6378.388 * 3.141592 / 180 + 1.0)
    with pytest.raises(ValueError, match="not a coordinate type"):
        tsplib_distances(c, "XRAY1")


@pytest.mark.parametrize("fmt", [f for f in EDGE_WEIGHT_FORMATS if f != "FUNCTION"])
def test_every_edge_weight_format_round_trips(tmp_path, fmt):
    rng = np.random.default_rng(1)
    W = rng.integers(1, 100, (7, 7))
    W = np.triu(W, 1)
    W = W + W.T
    f = tmp_path / "m.tsp"
    write_tsplib(f, distances=W, edge_weight_format=fmt)
    inst = read_tsplib(f)
    assert inst.edge_weight_format == fmt
    assert np.array_equal(inst.distance_matrix(), W)
    write_tsplib(tmp_path / "again.tsp", inst)
    assert np.array_equal(read_tsplib(tmp_path / "again.tsp").distance_matrix(), W)


def test_coordinates_fixed_edges_and_tours_round_trip(tmp_path, shared_instances):
    inst = read_tsplib(shared_instances / "tsplib" / "linhp318.tsp")
    write_tsplib(tmp_path / "x.tsp", inst)
    back = read_tsplib(tmp_path / "x.tsp")
    assert back.fixed_edges == inst.fixed_edges and np.array_equal(back.distance_matrix(), inst.distance_matrix())
    order = list(np.random.default_rng(0).permutation(inst.n))
    write_tour(tmp_path / "x.tour", order, comment="a random tour")
    assert read_tour(tmp_path / "x.tour", inst.n) == order
    asym = np.array([[0, 1, 2], [3, 0, 4], [5, 6, 0]])
    write_tsplib(tmp_path / "a.atsp", distances=asym)
    a = read_tsplib(tmp_path / "a.atsp")
    assert a.type == "ATSP" and np.array_equal(a.distance_matrix(), asym)
    with pytest.raises(ValueError, match="symmetric"):
        write_tsplib(tmp_path / "b.tsp", distances=asym, edge_weight_format="UPPER_ROW")


GOOD = """NAME : t
TYPE : TSP
DIMENSION : 3
EDGE_WEIGHT_TYPE : EUC_2D
NODE_COORD_SECTION
1 0 0
2 3 4
3 0 4
EOF
"""


@pytest.mark.parametrize("text, line, match", [
    (GOOD.replace("DIMENSION : 3", "DIMENSION : three"), 3, "not an integer"),
    (GOOD.replace("2 3 4", "2 3 x"), 7, "'x' is not a number"),
    (GOOD.replace("3 0 4\n", ""), 8, "expected 9 numbers"),
    (GOOD.replace("EUC_2D", "XRAY9"), 4, "EDGE_WEIGHT_TYPE 'XRAY9'"),
    (GOOD.replace("NAME : t", "NAME t"), 1, "KEY : value"),
    (GOOD.replace("NAME : t", "COLOUR : red"), 1, "unknown specification keyword"),
    (GOOD.replace("DIMENSION : 3\n", ""), 4, "before DIMENSION"),
    (GOOD.replace("3 0 4", "2 0 4"), 6, "node ids"),
    (GOOD.replace("EDGE_WEIGHT_TYPE : EUC_2D", "EDGE_WEIGHT_TYPE : EXPLICIT\nEDGE_WEIGHT_FORMAT : DIAGONAL"),
     5, "EDGE_WEIGHT_FORMAT 'DIAGONAL'"),
])
def test_malformed_files_name_file_and_line(text, line, match):
    with pytest.raises(ParseError, match=match) as info:
        parse_tsplib(text, path="bad.tsp")
    assert info.value.path == "bad.tsp" and info.value.line == line
    assert str(info.value).startswith(f"bad.tsp:{line}:")


def test_malformed_tours_and_missing_files(tmp_path):
    with pytest.raises(ParseError, match="permutation"):
        parse_tour("DIMENSION : 3\nTOUR_SECTION\n1 2 2\n-1\nEOF\n", "t.tour")
    with pytest.raises(ParseError, match="no TOUR_SECTION"):
        parse_tour("NAME : x\n", "t.tour")
    with pytest.raises(ParseError, match="cannot read"):
        read_tsplib(tmp_path / "absent.tsp")
    with pytest.raises(ParseError, match="below 2"):
        parse_tsplib(GOOD.replace("DIMENSION : 3", "DIMENSION : 1"), "one.tsp")



def test_exact_coordinates_keep_every_decimal_and_refuse_files_without_them(tmp_path):
    from instances.tsplib import read_exact_coordinates

    f = tmp_path / "dec.tsp"
    f.write_text(GOOD.replace("2 3 4", "2 3.125 -4.5").replace("3 0 4", "3 1e2 0.1"))
    X, scale = read_exact_coordinates(f)
    assert scale == 1000 and X.tolist() == [[0, 0], [3125, -4500], [100000, 100]]
    g = tmp_path / "matrix.tsp"
    g.write_text("NAME : m\nTYPE : TSP\nDIMENSION : 3\nEDGE_WEIGHT_TYPE : EXPLICIT\n"
                 "EDGE_WEIGHT_FORMAT : UPPER_ROW\nEDGE_WEIGHT_SECTION\n1 2 3\nEOF\n")
    with pytest.raises(ParseError, match="2D coordinates"):
        read_exact_coordinates(g)


SMALL = ["burma14", "ulysses16", "gr17", "bays29", "att48", "eil51", "berlin52"]
MORE = ["ulysses22", "fri26", "bayg29", "dantzig42", "swiss42", "gr48", "hk48", "brazil58", "st70", "eil76",
        "kroA100", "rd100", "gr120"]


@pytest.mark.parametrize("name", SMALL + ([] if QUICK else MORE))
def test_branch_and_cut_proves_tsplib_optimum(shared_instances, name):
    inst = read_tsplib(shared_instances / "tsplib" / f"{name}.tsp")
    tp = inst.to_tour_problem()
    r = solve(tp, "highs-bc", time_limit=120)
    assert r.status is Status.OPTIMAL, r.message
    assert r.objective == inst.known_optimum == r.bound
    assert inst.tour_length(r.solution) == inst.known_optimum
    for method in ("2opt", "oropt"):
        assert solve(tp, method, seed=0).objective >= inst.known_optimum
