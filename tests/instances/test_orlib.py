"""OR-Library set-cover readers: tiny files written here, malformed files, and the real 4.1."""

import numpy as np
import pytest

from instances import ParseError
from instances.orlib import orlib_scp_name, read_orlib_scp, read_steiner_triple


def write(tmp_path, text, name="x.txt"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_reads_wrapped_costs_and_rows(tmp_path):
    d = read_orlib_scp(write(tmp_path, "3 4\n 5 6\n 7 8\n2 1 4\n1\n 2\n3 1 2 3\n"))
    assert (d.num_rows, d.num_cols) == (3, 4)
    assert d.costs.tolist() == [5, 6, 7, 8]
    assert d.incidence.toarray().tolist() == [[1, 0, 0, 1], [0, 1, 0, 0], [1, 1, 1, 0]]


@pytest.mark.parametrize("text, where", [
    ("2 3\n1 2\n", "column costs"),
    ("1 2\n1 1\n3 1 2\n", "ends inside row 1"),
    ("1 2\n1 1\n1 5\n", "outside 1..2"),
    ("1 2\n1 1\n0\n", "covered by no column"),
    ("1 2\n1 x\n1 1\n", "expected a number"),
    ("1 2\n1 1\n1 1\n7\n", "unexpected data"),
])
def test_malformed_files_name_the_problem(tmp_path, text, where):
    with pytest.raises(ParseError, match=where):
        read_orlib_scp(write(tmp_path, text))


def test_steiner_triples(tmp_path):
    d = read_steiner_triple(write(tmp_path, "3 1\n1 2 3\n", "data.3"))
    assert d.name == "stn3" and d.costs.tolist() == [1, 1, 1]
    with pytest.raises(ParseError):
        read_steiner_triple(write(tmp_path, "3 2\n1 2 3\n", "data.bad"))


def test_names():
    assert orlib_scp_name("5.10") == "scp510" and orlib_scp_name("B.2") == "scpb2"
    with pytest.raises(ValueError):
        orlib_scp_name("41")


def test_real_scp41(shared_instances):
    d = read_orlib_scp(shared_instances / "setcover" / "scp41.txt")
    assert (d.num_rows, d.num_cols) == (200, 1000)
    assert np.diff(d.incidence.indptr).min() >= 1
    assert d.costs.min() >= 1 and d.costs.max() <= 100
