"""Geometry for the planning models: polygon maps, visibility, shortest paths among obstacles,
window intervals along paths.

Public names are looked up lazily in the submodules (``polygon_map``, ``visibility_graph``,
``partition``, ...) through their ``__all__``, so ``from formulations.geometry import PolygonMap``
and ``formulations.PolygonMap`` both work.
"""

from __future__ import annotations

import importlib
import pkgutil


def _submodules():
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if not info.name.startswith("_"):
            yield info.name


def __getattr__(name: str):
    if name.startswith("__"):
        raise AttributeError(name)
    for mod_name in _submodules():
        mod = importlib.import_module(f"{__name__}.{mod_name}")
        if name in getattr(mod, "__all__", ()):
            globals()[name] = getattr(mod, name)
            return globals()[name]
    raise AttributeError(f"module 'formulations.geometry' has no name {name!r}")


def __dir__():
    names = []
    for mod_name in _submodules():
        names += list(getattr(importlib.import_module(f"{__name__}.{mod_name}"), "__all__", ()))
    return sorted(names)


class _AllNames:
    """``__all__`` computed on first use (imports the submodules)."""

    def __iter__(self):
        return iter(__dir__())

    def __contains__(self, name):
        return name in __dir__()


__all__ = _AllNames()
