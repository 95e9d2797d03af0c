"""``navopt`` as a new user meets it (issue 14, item 6): both spellings of ``--methods``, clear errors
for a model file with a missing key, a corrupt store and a malformed suite file, the model's own
methods named for an unknown method, ``--version``, where ``report`` wrote, a short ``solve`` summary,
``--verbose``."""

from __future__ import annotations

import json
import math
import sqlite3
from pathlib import Path

import pytest

import formulations as F
from formulations.app.cli import main
from formulations.app.serialize import dump_model
from formulations.geometry.polygon_map import two_holes_map


@pytest.fixture
def kpaths_file(tmp_path) -> Path:
    path = tmp_path / "kpaths.json"
    dump_model(F.KDisjointPaths.from_windows([("a", 0, 6), ("b", 4, 10), ("c", 0, 10)], k=2, length=10), path)
    return path


def test_methods_comma_and_space_separated(tmp_path, capsys):
    for spelling in (["highs,ssp"], ["highs", "ssp"], ["highs,", "ssp"]):
        store = tmp_path / f"{len(spelling)}-{spelling[0]}.sqlite"
        assert main(["compare", "--suite", "forms", "--quick", "--methods", *spelling, "--executor", "inline",
                     "--no-progress", "--store", str(store)]) == 0
        out = capsys.readouterr().out
        assert "highs" in out and "ssp" in out and "apply to none" not in out


def test_a_model_file_with_a_missing_key_is_a_clear_error(tmp_path, kpaths_file, capsys):
    doc = json.loads(kpaths_file.read_text())
    del doc["data"]["k"]
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps(doc))
    assert main(["solve", str(bad), "--method", "greedy"]) == 2
    err = capsys.readouterr().err
    assert "bad.json" in err and "'k'" in err and "Traceback" not in err and "KeyError" not in err
    (tmp_path / "nojson.json").write_text("{not json")
    assert main(["solve", str(tmp_path / "nojson.json"), "--method", "greedy"]) == 2
    assert "nojson.json is not valid JSON" in capsys.readouterr().err


def test_a_malformed_file_in_a_suite_folder_is_named(tmp_path, kpaths_file, capsys):
    folder = tmp_path / "suite"
    folder.mkdir()
    (folder / "good.json").write_text(kpaths_file.read_text())
    (folder / "broken.json").write_text('{"model": "KDisjointPaths", "data": {"windows": []}}')
    assert main(["compare", "--suite", str(folder), "--methods", "greedy", "--executor", "inline",
                 "--no-progress"]) == 2
    assert "broken.json" in capsys.readouterr().err


def test_a_corrupt_store_is_a_clear_error_with_the_way_out(tmp_path, capsys):
    store = tmp_path / "runs.sqlite"
    store.write_bytes(b"this is not a database" * 100)
    assert main(["report", str(store)]) == 2
    err = capsys.readouterr().err
    assert "runs.sqlite" in err and "new" in err and "Traceback" not in err
    with sqlite3.connect(tmp_path / "other.sqlite") as db:  # SQLite, but not a store
        db.execute("CREATE TABLE t (x)")
    assert main(["compare", "--suite", "forms", "--quick", "--methods", "highs", "--store",
                 str(tmp_path / "other.sqlite"), "--executor", "inline", "--no-progress"]) == 2
    assert "other.sqlite" in capsys.readouterr().err


def test_an_unknown_method_lists_the_models_own_methods(kpaths_file, capsys):
    assert main(["solve", str(kpaths_file), "--method", "gredy"]) == 2
    err = capsys.readouterr().err
    assert "gredy" in err and "greedy" in err and "ssp" in err


def test_version(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.startswith("navopt ")


def test_report_says_where_it_wrote(tmp_path, capsys, monkeypatch):
    store = tmp_path / "runs.sqlite"
    assert main(["compare", "--suite", "forms", "--quick", "--methods", "highs", "--store", str(store),
                 "--executor", "inline", "--no-progress"]) == 0
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    assert main(["report", str(store)]) == 0
    out = capsys.readouterr().out
    assert str((tmp_path / "report.html").resolve()) in out and (tmp_path / "report.html").is_file()


def test_solve_prints_a_summary_not_an_array(tmp_path, capsys):
    path = tmp_path / "watchman.json"
    dump_model(F.WatchmanRoute(two_holes_map(), math.inf), path)
    assert main(["solve", str(path), "--method", "decoupled", "--time-limit", "30"]) == 0
    out = capsys.readouterr().out
    assert len(out.splitlines()) <= 12, out
    assert all(len(line) <= 400 for line in out.splitlines())
    assert "status    feasible" in out and "stopped   " in out


def test_solve_verbose_shows_the_solver_log(kpaths_file, capfd):
    assert main(["solve", str(kpaths_file), "--method", "highs"]) == 0
    quiet = capfd.readouterr().out
    assert main(["solve", str(kpaths_file), "--method", "highs", "--verbose"]) == 0
    loud = capfd.readouterr().out
    assert len(loud.splitlines()) > len(quiet.splitlines()) + 3 and "HiGHS" in loud


def test_methods_details_lists_options(kpaths_file, capsys):
    assert main(["methods", str(kpaths_file), "--details"]) == 0
    out = capsys.readouterr().out
    assert "greedy" in out and "time_limit, seed, threads, verbose" in out


def test_exit_codes_are_documented():
    text = (Path(__file__).resolve().parents[1] / "docs" / "cli.md").read_text()
    assert "Exit codes" in text and "dump_model" in text and '"model"' in text
