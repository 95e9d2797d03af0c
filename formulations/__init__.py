"""The robot-planning models of the seed papers, as declarative models.

Every model is a frozen dataclass validated at construction, compiles to the forms of
:mod:`solvers`, registers the papers' own methods, and checks any answer with ``verify()``.
Names are looked up lazily in the family modules, so importing :mod:`formulations` is cheap and
a new family module needs no registration here.

Examples
--------
>>> import formulations as F
>>> F.KDisjointPaths.__name__
'KDisjointPaths'
"""

from __future__ import annotations

import importlib
import pkgutil

_SKIP = {"cli", "demo"}
_cache: dict[str, object] = {}


def _family_modules():
    for info in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if not info.name.startswith("_") and info.name not in _SKIP:
            yield info.name


def __getattr__(name: str):
    if name.startswith("__"):
        raise AttributeError(name)
    if name in _cache:
        return _cache[name]
    for mod_name in _family_modules():
        mod = importlib.import_module(f"{__name__}.{mod_name}")
        if name in getattr(mod, "__all__", ()):
            _cache[name] = getattr(mod, name)
            return _cache[name]
    raise AttributeError(f"module 'formulations' has no model or helper named {name!r}")


def model_classes() -> dict[str, type]:
    """``{class name: class}`` of every model in the family modules (imports them all)."""
    from solvers import Model

    out = {}
    for mod_name in _family_modules():
        mod = importlib.import_module(f"{__name__}.{mod_name}")
        for name in getattr(mod, "__all__", ()):
            obj = getattr(mod, name)
            if isinstance(obj, type) and issubclass(obj, Model):
                out[name] = obj
    return out
