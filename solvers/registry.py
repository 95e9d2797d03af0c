"""The back-end registry: which names exist, which forms each takes, and whether it is installed.

Every module in :mod:`solvers.backends` declares a module-level list ``BACKENDS`` of
:class:`Backend` entries and imports its native package only inside its functions, so the registry
can say what exists and what is installed *without importing any solver*.  Adding a back-end is
adding a module; nothing else needs editing.

Examples
--------
>>> from solvers.forms import LinearProgram
>>> "highs" in backend_names()
True
>>> find_backend("highs", LinearProgram).kind
'exact'
"""

from __future__ import annotations

import importlib
import importlib.util
import pkgutil
from dataclasses import dataclass
from functools import lru_cache
from typing import Callable

from . import backends as pkg
from .errors import BackendUnavailable, UnsupportedForm
from .forms import Form

__all__ = ["Backend", "all_backends", "backend_names", "find_backend", "backends_for", "accepting_backends",
           "split_method"]


@dataclass(frozen=True)
class Backend:
    """One back-end's entry for one form.

    Parameters
    ----------
    name : str
        The method name users pass to ``solve`` (``"highs"``, ``"networkx"``, ...).
    form : type
        The form class it accepts.
    function : str
        ``"module:function"`` of the solving function, called as
        ``function(form, *, time_limit, seed, threads, inner, **options) -> Result``.
    requires : tuple of str
        Import names that must be installed (checked with ``importlib.util.find_spec``).
    extra : str
        The ``pip install navopt[extra]`` that brings them.
    kind : str
        ``"exact"``, ``"heuristic"`` or ``"bound"``.
    description : str
        One line for listings.
    accepts : callable, optional
        ``accepts(form) -> str | None``: ``None`` when the back-end takes this instance of the form,
        else the reason it refuses it (one salesman only, integer-scalable data, ...).  Checked by
        :func:`solvers.solve` before solving and by ``Model.methods()`` to list only what applies.
    """
    name: str
    form: type
    function: str
    requires: tuple[str, ...] = ()
    extra: str = ""
    kind: str = "exact"
    description: str = ""
    accepts: Callable[[Form], str | None] | None = None

    def refusal(self, form: Form) -> str | None:
        """Why this back-end refuses ``form`` (``None`` when it takes it)."""
        return None if self.accepts is None else self.accepts(form)

    @property
    def installed(self) -> bool:
        """True when every required package can be imported (nothing is imported to find out)."""
        return all(importlib.util.find_spec(r) is not None for r in self.requires)

    def load(self) -> Callable:
        """Import and return the solving function; :class:`BackendUnavailable` when not installed."""
        if not self.installed:
            missing = [r for r in self.requires if importlib.util.find_spec(r) is None]
            raise BackendUnavailable(
                f"back-end {self.name!r} needs {', '.join(missing)}: pip install 'navopt[{self.extra}]'")
        mod, fn = self.function.split(":")
        return getattr(importlib.import_module(mod), fn)


@lru_cache(maxsize=1)
def all_backends() -> tuple[Backend, ...]:
    """Every back-end entry declared by the modules of :mod:`solvers.backends`."""
    out: list[Backend] = []
    for info in sorted(pkgutil.iter_modules(pkg.__path__), key=lambda m: m.name):
        if info.name.startswith("_"):
            continue
        mod = importlib.import_module(f"{pkg.__name__}.{info.name}")
        out.extend(getattr(mod, "BACKENDS", ()))
    return tuple(out)


def backend_names() -> list[str]:
    """Sorted unique back-end names."""
    return sorted({b.name for b in all_backends()})


def split_method(method: str) -> tuple[str, str | None]:
    """``"cvxpy:SCIP"`` → ``("cvxpy", "SCIP")``; ``"highs"`` → ``("highs", None)``."""
    name, _, inner = method.partition(":")
    return name, (inner or None)


def backends_for(form_type: type, installed_only: bool = True) -> list[Backend]:
    """The back-ends that accept ``form_type`` (installed ones only, by default)."""
    return [b for b in all_backends() if issubclass(form_type, b.form) and (b.installed or not installed_only)]


def accepting_backends(form_type: type, compiled, installed_only: bool = True) -> list[Backend]:
    """The back-ends of ``form_type`` that take the instance ``compiled``: a form, or a callable that
    builds it (called at most once, and only when some back-end declares ``accepts``)."""
    out, form = [], None
    for b in backends_for(form_type, installed_only=installed_only):
        if b.accepts is not None:
            if form is None:
                form = compiled() if callable(compiled) and not isinstance(compiled, Form) else compiled
            if b.refusal(form) is not None:
                continue
        out.append(b)
    return out


def find_backend(name: str, form_type: type) -> Backend:
    """The entry of back-end ``name`` for ``form_type``.

    Raises
    ------
    ValueError
        No back-end of that name exists.
    UnsupportedForm
        It exists but does not take this form.
    """
    base, _ = split_method(name)
    entries = [b for b in all_backends() if b.name == base]
    if not entries:
        raise ValueError(f"method {name!r} is not a back-end; known back-ends: {', '.join(backend_names())}")
    for b in entries:
        if issubclass(form_type, b.form):
            return b
    forms = ", ".join(sorted({b.form.__name__ for b in entries}))
    raise UnsupportedForm(f"back-end {base!r} takes {forms}, not {form_type.__name__}")


def is_form_type(obj: object) -> bool:
    return isinstance(obj, type) and issubclass(obj, Form)
