"""The main job runs and every answer verifies."""

from formulations.app.demo import main


def test_demo_quick_runs_clean(capsys):
    assert main(quick=True) == 0
    out = capsys.readouterr().out
    assert "0 errors" in out and "OPTIMAL" in out and "INFEASIBLE" in out
