"""Every notebook in notebooks/ runs top to bottom in quick mode (NAVOPT_QUICK=1)."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from instances import shared_instances_dir

NOTEBOOKS = sorted((Path(__file__).resolve().parent.parent / "notebooks").glob("*.ipynb"))


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.name for p in NOTEBOOKS])
def test_notebook_executes(path, tmp_path):
    nbformat = pytest.importorskip("nbformat")
    nbclient = pytest.importorskip("nbclient")
    nb = nbformat.read(path, as_version=4)
    if nb.metadata.get("navopt", {}).get("needs_instances") and shared_instances_dir() is None:
        pytest.skip(f"{path.name} reads the shared benchmark data: ../shared/instances (or $NAVOPT_INSTANCES) is absent")
    os.environ.setdefault("NAVOPT_QUICK", "1")
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    errors = [o for c in nb.cells if c.cell_type == "code" for o in c.get("outputs", [])
              if o.get("output_type") == "error"]
    assert not errors
