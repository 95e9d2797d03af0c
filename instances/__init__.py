"""Instance readers (TSPLIB, GTSPLIB, OR-Library set cover, polygon maps, grid maps), seeded
generators and small bundled instances.

Public benchmark data is read from ``../shared/instances/`` (or ``$NAVOPT_INSTANCES``); see
:func:`shared_instances_dir`.
"""

from __future__ import annotations

import os
from pathlib import Path

__all__ = ["shared_instances_dir", "ParseError", "read_text", "decode_text"]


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


def decode_text(data: bytes, path="<bytes>") -> str:
    """``data`` decoded as UTF-8 text; binary or other-encoded input is a :class:`ParseError` naming
    the file and the line of the first bad byte (a NUL byte marks a binary file).

    Examples
    --------
    >>> decode_text(b"NAME : a\\nDIM\\xe9 : 3\\n", "x.tsp")
    Traceback (most recent call last):
    ...
    instances.ParseError: x.tsp:2: not UTF-8 text (byte 0xe9 at column 4)
    """
    nul = data.find(b"\x00")
    if nul >= 0:
        line = data.count(b"\n", 0, nul) + 1
        raise ParseError(path, line, "binary data (a NUL byte): not a text instance file")
    try:
        return data.decode("utf-8")
    except UnicodeDecodeError as exc:
        line = data.count(b"\n", 0, exc.start) + 1
        col = exc.start - (data.rfind(b"\n", 0, exc.start) + 1) + 1
        raise ParseError(path, line, f"not UTF-8 text (byte 0x{data[exc.start]:02x} at column {col})") from None


def read_text(path) -> str:
    """The text of the file ``path``: a :class:`ParseError` (not a raw ``OSError`` or
    ``UnicodeDecodeError``) when it cannot be read or is not UTF-8 text."""
    p = Path(path)
    try:
        data = p.read_bytes()
    except OSError as exc:
        raise ParseError(p, None, f"cannot read: {exc.strerror or exc}") from None
    return decode_text(data, p)
