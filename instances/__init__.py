"""Instance readers (TSPLIB, GTSPLIB, OR-Library set cover, polygon maps, grid maps), seeded
generators and small bundled instances.

Public benchmark data is read from ``../shared/instances/`` (or ``$NAVOPT_INSTANCES``); see
:func:`shared_instances_dir`.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["shared_instances_dir", "ParseError"]


class ParseError(ValueError):
    """A malformed instance file; the message names the file and the line."""

    def __init__(self, path, line: int | None, message: str):
        self.path = str(path)
        self.line = line
        where = f"{self.path}:{line}" if line is not None else self.path
        super().__init__(f"{where}: {message}")


def shared_instances_dir() -> Path | None:
    """The folder of public benchmark instances, or None where it is absent.

    Looks at ``$NAVOPT_INSTANCES``, then ``../shared/instances`` beside the repository (and beside
    the current directory).
    """
    env = os.environ.get("NAVOPT_INSTANCES")
    candidates = [Path(env)] if env else []
    here = Path(__file__).resolve().parent.parent
    candidates += [here.parent / "shared" / "instances", Path.cwd().parent / "shared" / "instances"]
    for c in candidates:
        if c.is_dir():
            return c
    return None
