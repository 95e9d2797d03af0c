"""Reader of Mennell's close-enough TSP instances (the TSP with disk neighbourhoods).

A ``.cetsp`` file has one line per point, ``x y`` or ``x y r``; the first line is the depot (radius
0 when given).  Files without a radius column take one radius for every disk from the caller (Mennell
ran them with several radii).

Examples
--------
>>> inst = parse_cetsp("0 0 0\\n3 0 1\\n3 4 1.5\\n", name="toy")
>>> inst.name, inst.depot.tolist(), inst.centers.shape, inst.radii.tolist()
('toy', [0.0, 0.0], (2, 2), [1.0, 1.5])

The model of an instance is :meth:`formulations.TSPN.from_cetsp`.
>>> parse_cetsp("0 0\\n3 0\\n", radius=0.5).radii.tolist()
[0.5]

References
----------
W. K. Mennell, "Heuristics for solving three routing problems: close-enough traveling salesman
problem, close-enough vehicle routing problem, sequence-dependent team orienteering problem",
PhD thesis, University of Maryland, 2009.
J. Faigl, "GSOA: Growing self-organizing array — unsupervised learning for the close-enough
traveling salesman problem and other routing problems", Neurocomputing 312:120–134, 2018.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from . import ParseError, read_text, shared_instances_dir

__all__ = ["CETSPInstance", "read_cetsp", "parse_cetsp", "cetsp_files"]


@dataclass(frozen=True, eq=False)
class CETSPInstance:
    """A close-enough TSP instance: a depot and disks (centre, radius).

    Attributes
    ----------
    name : str
    depot : numpy.ndarray, shape (2,)
    centers : numpy.ndarray, shape (n, 2)
    radii : numpy.ndarray, shape (n,)
    """
    name: str
    depot: np.ndarray
    centers: np.ndarray
    radii: np.ndarray

    @property
    def n(self) -> int:
        """Number of disks (the depot not counted)."""
        return int(self.radii.size)


def cetsp_files(folder: str = "cetsp-2d-cities_radius") -> list[Path]:
    """The ``.cetsp`` files of a folder of ``../shared/instances/cetsp`` (empty list where absent)."""
    d = shared_instances_dir()
    if d is None or not (d / "cetsp" / folder).is_dir():
        return []
    return sorted((d / "cetsp" / folder).glob("*.cetsp"))


def read_cetsp(path: str | Path, radius: float | None = None) -> CETSPInstance:
    """Read a ``.cetsp`` file; ``radius`` is required when the file has no radius column.

    Raises
    ------
    ParseError
        A malformed line, a negative radius, or a missing radius.
    """
    path = Path(path)
    return parse_cetsp(read_text(path), radius=radius, name=path.stem, source=path)


def parse_cetsp(text: str, radius: float | None = None, name: str = "cetsp",
                source: str | Path = "<string>") -> CETSPInstance:
    """Parse the text of a ``.cetsp`` file (see :func:`read_cetsp`)."""
    rows = []
    width = None
    for lineno, line in enumerate(text.splitlines(), start=1):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        try:
            nums = [float(t) for t in line.split()]
        except ValueError:
            raise ParseError(source, lineno, f"expected 'x y [r]', got {line!r}") from None
        if len(nums) not in (2, 3):
            raise ParseError(source, lineno, f"expected 2 or 3 numbers, got {len(nums)}")
        if width is None:
            width = len(nums)
        elif len(nums) != width:
            raise ParseError(source, lineno, f"line has {len(nums)} numbers, earlier lines have {width}")
        if not np.all(np.isfinite(nums)):
            raise ParseError(source, lineno, f"non-finite number in {line!r}")
        if len(nums) == 3 and nums[2] < 0:
            raise ParseError(source, lineno, f"radius {nums[2]} is negative")
        rows.append(nums)
    if len(rows) < 2:
        raise ParseError(source, None, "a CETSP file needs a depot and at least one disk")
    arr = np.asarray(rows)
    if width == 2:
        if radius is None:
            raise ParseError(source, None, "the file has no radius column: pass radius=")
        if not radius > 0:
            raise ParseError(source, None, f"radius must be positive, got {radius}")
        radii = np.full(len(rows) - 1, float(radius))
    else:
        radii = arr[1:, 2].copy()
    return CETSPInstance(name, arr[0, :2].copy(), arr[1:, :2].copy(), radii)
