"""JSON round-trip of models: ``{"model": "<ClassName>", "data": {...}}``.

A model class supports it by implementing ``to_dict()`` (plain JSON data) and the classmethod
``from_dict(data)``.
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


def model_from_json(text: str):
    """The model of a JSON text written by :func:`model_to_json`."""
    doc = json.loads(text)
    if not isinstance(doc, dict) or "model" not in doc or "data" not in doc:
        raise ValueError("model JSON must be an object with keys 'model' and 'data'")
    classes = model_classes()
    cls = classes.get(doc["model"])
    if cls is None:
        raise ValueError(f"model = {doc['model']!r} is not a known model; known: {', '.join(sorted(classes))}")
    return cls.from_dict(doc["data"])


def dump_model(model: Any, path: str | Path) -> None:
    """Write a model to a JSON file."""
    Path(path).write_text(model_to_json(model))


def load_model(path: str | Path):
    """Read a model from a JSON file."""
    return model_from_json(Path(path).read_text())
