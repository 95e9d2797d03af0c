"""Execute notebooks in place: ``python notebooks/src/execute.py notebooks/01_*.ipynb`` (quick mode
when NAVOPT_QUICK=1)."""

import sys
from pathlib import Path

import nbclient
import nbformat

for name in sys.argv[1:]:
    path = Path(name)
    nb = nbformat.read(path, as_version=4)
    nbclient.NotebookClient(nb, timeout=1200, kernel_name="python3",
                            resources={"metadata": {"path": str(path.parent)}}).execute()
    nbformat.write(nb, path)
    print("executed", path)
