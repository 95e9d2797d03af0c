"""Readers and writers for polygonal maps with holes.

Two formats:

* the text format of J. Faigl's benchmark maps (``potholes.txt`` and the maps of
  http://purl.org/faigl/tsp/): blocks introduced by ``[SCALE]`` (one number, metres per unit),
  ``[BORDER]`` (the outer polygon) and ``[OBSTACLE]`` (one block per hole), each followed by lines
  ``x y``; blank lines and ``#`` comments are ignored;
* JSON: ``{"border": [[x, y], ...], "holes": [[[x, y], ...], ...], "name": "..."}`` in metres.

Both return plain data (a dict with ``border``, ``holes``, ``name`` in metres); build the validated
model object with :meth:`formulations.geometry.PolygonMap.from_dict` (or ``PolygonMap.read``).

References
----------
Faigl 2013, A1 §5 and Table 1 (digest §1.5): the benchmark maps and their ``[SCALE]`` in cm.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

from . import ParseError, read_text

__all__ = ["read_polygon_map", "write_polygon_map", "parse_polygon_map_text"]

_SECTIONS = ("SCALE", "BORDER", "OBSTACLE")


def parse_polygon_map_text(text: str, path: str = "<string>") -> dict:
    """Parse the ``[SCALE]``/``[BORDER]``/``[OBSTACLE]`` text format; coordinates are multiplied by
    the scale (so the result is in metres).

    Raises
    ------
    ParseError
        An unknown section, a malformed number line, a missing or repeated border, a polygon with
        fewer than 3 vertices; the message names the file and the line.

    Examples
    --------
    >>> d = parse_polygon_map_text("[SCALE]\\n0.01\\n[BORDER]\\n0 0\\n100 0\\n100 100\\n0 100\\n"
    ...                            "[OBSTACLE]\\n10 10\\n20 10\\n20 20\\n")
    >>> d["border"][1], len(d["holes"])
    ([1.0, 0.0], 1)
    """
    scale = 1.0
    scale_seen = False
    border = None
    holes: list[list[list[float]]] = []
    section = None
    current: list[list[float]] | None = None
    starts: dict[int, int] = {}

    def close(lineno):
        if current is not None and section in ("BORDER", "OBSTACLE") and len(current) < 3:
            where = "border" if section == "BORDER" else f"obstacle {len(holes)}"
            raise ParseError(path, starts.get(id(current), lineno),
                             f"{where} has {len(current)} vertices, needs at least 3")

    for lineno, raw in enumerate(text.splitlines(), start=1):
        line = raw.split("#", 1)[0].strip()
        if not line:
            continue
        if line.startswith("["):
            if not line.endswith("]"):
                raise ParseError(path, lineno, f"malformed section header {line!r}")
            name = line[1:-1].strip().upper()
            if name not in _SECTIONS:
                raise ParseError(path, lineno, f"unknown section [{name}]; expected one of "
                                 + ", ".join(f"[{s}]" for s in _SECTIONS))
            close(lineno)
            section = name
            if name == "BORDER":
                if border is not None:
                    raise ParseError(path, lineno, "a second [BORDER] section")
                border = []
                current = border
            elif name == "OBSTACLE":
                current = []
                holes.append(current)
            else:
                current = None
            if current is not None:
                starts[id(current)] = lineno
            continue
        if section is None:
            raise ParseError(path, lineno, f"data {line!r} before any section header")
        parts = line.split()
        try:
            values = [float(v) for v in parts]
        except ValueError:
            raise ParseError(path, lineno, f"expected numbers, got {line!r}") from None
        if not all(math.isfinite(v) and abs(v) <= 1e15 for v in values):
            raise ParseError(path, lineno, f"numbers must be finite and at most 1e15 in magnitude, got {line!r}")
        if section == "SCALE":
            if scale_seen or len(values) != 1 or not values[0] > 0:
                raise ParseError(path, lineno, f"[SCALE] takes one positive number, got {line!r}")
            scale, scale_seen = values[0], True
            continue
        if len(values) != 2:
            raise ParseError(path, lineno, f"expected 'x y', got {line!r}")
        current.append(values)
    close(None)
    if border is None:
        raise ParseError(path, None, "no [BORDER] section")
    sc = lambda pts: [[x * scale, y * scale] for x, y in pts]  # noqa: E731
    if abs(scale) * max((abs(v) for pt in [*border, *(p for h in holes for p in h)] for v in pt), default=0) > 1e15:
        raise ParseError(path, None, f"[SCALE] {scale} makes coordinates larger than 1e15")
    return {"border": sc(border), "holes": [sc(h) for h in holes], "name": Path(path).stem, "scale": scale}


def read_polygon_map(path) -> dict:
    """Read a polygon map file: ``.json`` as JSON, anything else as the ``[BORDER]`` text format.

    Returns
    -------
    dict
        ``{"border": [[x, y], ...], "holes": [...], "name": <file stem>}`` in metres.

    Raises
    ------
    ParseError
        A malformed file (message with file and line).
    """
    path = Path(path)
    text = read_text(path)
    if path.suffix.lower() == ".json":
        try:
            data = json.loads(text)
        except json.JSONDecodeError as exc:
            raise ParseError(path, exc.lineno, f"invalid JSON: {exc.msg}") from None
        if not isinstance(data, dict) or "border" not in data:
            raise ParseError(path, None, "a polygon map JSON must be an object with a 'border' key")
        data.setdefault("holes", [])
        data.setdefault("name", path.stem)
        return data
    return parse_polygon_map_text(text, str(path))


def write_polygon_map(data, path, scale: float = 1.0) -> None:
    """Write a map (a dict as returned by :func:`read_polygon_map`, or any object with ``to_dict``)
    to ``path``: JSON for ``.json``, otherwise the text format with coordinates divided by
    ``scale``."""
    if hasattr(data, "to_dict"):
        data = data.to_dict()
    path = Path(path)
    if path.suffix.lower() == ".json":
        path.write_text(json.dumps({"border": [list(map(float, p)) for p in data["border"]],
                                    "holes": [[list(map(float, p)) for p in h] for h in data["holes"]],
                                    "name": data.get("name", path.stem)}, indent=1))
        return
    lines = ["[SCALE]", repr(float(scale)), "", "[BORDER]"]
    lines += [f"{x / scale!r} {y / scale!r}" for x, y in data["border"]]
    for h in data["holes"]:
        lines += ["", "[OBSTACLE]"] + [f"{x / scale!r} {y / scale!r}" for x, y in h]
    path.write_text("\n".join(lines) + "\n")
