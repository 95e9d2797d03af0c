"""README's tour and CLI examples run exactly as written (issue 14, "done when").

The Python blocks of "A short tour" are executed in order in one namespace from the repository root
(so ``../shared/instances`` resolves as in the README); the ``navopt`` lines of the command-line block
are run, each as written, in a scratch folder holding the ``model.json`` they name (written with
``dump_model``).  ``navopt demo`` runs its quick version when ``NAVOPT_QUICK`` is set.
"""

from __future__ import annotations

import os
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _tour_blocks() -> list[str]:
    tour = README.split("## A short tour", 1)[1].split("\n## ", 1)[0]
    return re.findall(r"```python\n(.*?)```", tour, flags=re.S)


def _cli_lines() -> list[str]:
    """The ``navopt`` lines of the plain (not ``python``) fenced blocks of the README's tour."""
    tour = README.split("## A short tour", 1)[1].split("\n## ", 1)[0]
    out, fence = [], None
    for line in tour.splitlines():
        if line.startswith("```"):
            fence = None if fence is not None else line[3:].strip()
        elif fence == "" and line.strip().startswith("navopt "):
            out.append(line.strip())
    return out


def _navopt() -> list[str]:
    exe = shutil.which("navopt") or str(ROOT / ".venv" / "bin" / "navopt")
    return [exe] if Path(exe).exists() else [sys.executable, "-m", "formulations.app.cli"]


@pytest.mark.parametrize("index", range(len(_tour_blocks())))
def test_readme_tour_block_runs_as_written(index, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    code = _tour_blocks()[index]
    for path in re.findall(r'"(\.\./shared/[^"]+)"', code):
        if not (ROOT / path).exists():
            pytest.skip(f"{path} is absent here (the shared benchmark data)")
    monkeypatch.chdir(ROOT)
    namespace: dict = {}
    for earlier in _tour_blocks()[:index]:  # the blocks build on each other, as in a session
        exec(compile(earlier, f"README block {index}", "exec"), namespace)
    exec(compile(code, f"README block {index + 1}", "exec"), namespace)


def test_readme_has_cli_examples():
    assert len(_cli_lines()) >= 4


@pytest.mark.parametrize("line", _cli_lines())
def test_readme_cli_example_runs_as_written(line, tmp_path):
    import formulations as F
    from formulations.app.serialize import dump_model

    dump_model(F.KDisjointPaths.from_windows([("L1", 0, 5), ("L2", 3, 9), ("L3", 0, 4), ("L4", 8, 12)], k=1),
               tmp_path / "model.json")
    argv = shlex.split(line)
    env = {**os.environ, "PYTHONPATH": str(ROOT), "MPLBACKEND": "Agg"}
    if argv[:2] == ["navopt", "report"] and not (tmp_path / argv[2]).exists():
        compare_line = next(x for x in _cli_lines() if x.startswith("navopt compare"))
        subprocess.run(_navopt() + shlex.split(compare_line)[1:], cwd=tmp_path, env=env, capture_output=True,
                       timeout=600)
    done = subprocess.run(_navopt() + argv[1:], cwd=tmp_path, env=env, capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, f"{line!r} exited {done.returncode}:\n{done.stdout[-2000:]}\n{done.stderr[-2000:]}"
