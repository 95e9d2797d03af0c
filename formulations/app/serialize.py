"""JSON round-trip of models: ``{"model": "<ClassName>", "data": {...}}``.

A model class supports it by implementing ``to_dict()`` (plain JSON data) and the classmethod
``from_dict(data)``.  A file that is not JSON, lacks a key or holds a bad value is a ``ValueError``
naming the file and what is wrong (never a bare ``KeyError``); ``docs/cli.md`` describes the format.

Examples
--------
>>> import formulations as F
>>> p = F.KDisjointPaths.from_windows([("a", 0, 6), ("b", 4, 10)], k=1, length=10)
>>> type(model_from_json(model_to_json(p))).__name__
'KDisjointPaths'
>>> model_from_json('{"model": "KDisjointPaths", "data": {"windows": [["a", 0, 6], ["b", 4, 10]]}}')
Traceback (most recent call last):
...
ValueError: model JSON of KDisjointPaths: its "data" misses the key 'k' (a KDisjointPaths has the keys k, windows, ...; write one with formulations.app.serialize.dump_model to see them all)
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from .. import model_classes

__all__ = ["dump_model", "load_model", "model_to_json", "model_from_json"]


def model_to_json(model: Any) -> str:
    """The JSON text of a model."""
    return json.dumps({"model": type(model).__name__, "data": model.to_dict()}, indent=1)


#: keys of ``data`` that each model's ``to_dict()`` writes, for messages (filled on first use)
_KEYS: dict[str, list[str]] = {}


def model_from_json(text: str, source: str = "model JSON"):
    """The model of a JSON text written by :func:`model_to_json` (``source`` names it in errors)."""
    try:
        doc = json.loads(text)
    except json.JSONDecodeError as exc:
        raise ValueError(f"{source} is not valid JSON: {exc}") from None
    if not isinstance(doc, dict) or "model" not in doc or "data" not in doc:
        raise ValueError(f"{source} must be an object with keys 'model' and 'data' (see docs/cli.md)")
    classes = model_classes()
    cls = classes.get(doc["model"])
    if cls is None:
        raise ValueError(f"{source}: model = {doc['model']!r} is not a known model; known: "
                         f"{', '.join(sorted(classes))}")
    if not isinstance(doc["data"], dict):
        raise ValueError(f"{source}: \"data\" must be an object, got {type(doc['data']).__name__}")
    try:
        return cls.from_dict(doc["data"])
    except KeyError as exc:
        where = f"{source} of {cls.__name__}" if source == "model JSON" else f"{source} ({cls.__name__})"
        raise ValueError(f"{where}: its \"data\" misses the key {exc.args[0]!r} (a {cls.__name__} has the "
                         f"keys {', '.join(sorted(set(doc['data']) | {exc.args[0]}))}, ...; write one with "
                         f"formulations.app.serialize.dump_model to see them all)") from None
    except (TypeError, ValueError, IndexError) as exc:
        raise ValueError(f"{source} ({cls.__name__}): {type(exc).__name__}: {exc}") from None


def dump_model(model: Any, path: str | Path) -> None:
    """Write a model to a JSON file."""
    Path(path).write_text(model_to_json(model))


def load_model(path: str | Path):
    """Read a model from a JSON file (errors name the file)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"no model file at {path}")
    return model_from_json(path.read_text(), source=str(path))
