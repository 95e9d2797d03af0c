"""The base class of declarative models and the decorator that registers a model's own methods.

A model is a frozen dataclass of plain data.  It says which forms it compiles to
(:meth:`Model.forms`), compiles to one (:meth:`Model.compile` → ``(ir, decode)``), and judges any
solution independently (:meth:`Model.verify`).  Heuristics and special-purpose algorithms of the
papers are registered on the model class with :func:`method` and are called by name through
:func:`solvers.solve` exactly like back-ends.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, ClassVar

from .forms import Form
from .registry import accepting_backends
from .result import Result, Verdict
from .solving import SOLVE_OPTIONS, method_options, solve

__all__ = ["Model", "method", "ModelMethod", "method_details"]


@dataclass(frozen=True)
class ModelMethod:
    """A method a model registers: its name, kind, the function and when it applies."""
    name: str
    kind: str
    function: Callable[..., Result]
    applies: Callable[[Any], bool] | None = None
    description: str = ""


def method(name: str, kind: str = "heuristic", applies: Callable[[Any], bool] | None = None):
    """Register the decorated function as the model method ``name``.

    The function is called as ``fn(model, *, time_limit, seed, threads, **options)`` and returns a
    :class:`Result` whose ``solution`` is the model's solution type (its objective is recomputed by
    ``verify()``).  ``kind`` is ``"exact"`` when a theorem makes the method optimal, ``"heuristic"``
    otherwise, ``"bound"`` for relaxations; ``applies(model)`` says whether it applies to an instance.
    """
    if kind not in ("exact", "heuristic", "bound"):
        raise ValueError(f"kind must be 'exact', 'heuristic' or 'bound', got {kind!r}")

    def deco(fn):
        doc = (fn.__doc__ or "").strip().splitlines()
        fn.__navopt_method__ = ModelMethod(name, kind, fn, applies, doc[0] if doc else "")
        return fn

    return deco


class Model:
    """Base class of the declarative models (subclasses are frozen dataclasses).

    Subclasses implement :meth:`forms`, :meth:`compile` and :meth:`verify`, and may register methods
    with :func:`method`.  :meth:`solve` and :meth:`methods` come for free.
    """
    model_methods: ClassVar[dict[str, ModelMethod]] = {}

    def __init_subclass__(cls, **kw):
        super().__init_subclass__(**kw)
        found = dict(getattr(cls, "model_methods", {}))
        for attr in vars(cls).values():
            fn = getattr(attr, "__func__", attr)
            mm = getattr(fn, "__navopt_method__", None)
            if mm is not None:
                found[mm.name] = mm
        cls.model_methods = found

    # --- to be provided by subclasses -------------------------------------------------------
    def forms(self) -> tuple[type[Form], ...]:
        """The forms this model compiles to, in order of preference."""
        return ()

    def compile(self, form: type[Form]) -> tuple[Form, Callable[[Any], Any]]:
        """Compile to ``form``; return ``(ir, decode)`` where ``decode`` maps a raw solution of the
        IR to the model's solution type."""
        raise NotImplementedError

    def verify(self, solution: Any) -> Verdict:
        """Check ``solution`` against the model's own data and recompute its objective."""
        raise NotImplementedError

    def presolve(self) -> Result | None:
        """A result reached from the model's data alone, before any compile (for instance
        ``INFEASIBLE`` with a certificate when a goal is unreachable); ``solve()`` returns it for
        back-end methods instead of compiling.  None (the default) means "compile and solve"."""
        return None

    def infeasibility_certificate(self) -> Any:
        """Evidence of infeasibility, computed independently of any solver (None if not offered)."""
        return None

    def verify_certificate(self, certificate: Any) -> Verdict:
        """Check an infeasibility certificate; feasible=True means the certificate is valid."""
        return Verdict(False, None, ("this model does not check certificates",))

    # --- provided -------------------------------------------------------------------------
    def __getstate__(self) -> dict:
        """Pickle the data, never a model's ``_cache`` of derived data (rebuilt on first use after loading):
        models pickle at any time, before or after solving."""
        state = dict(self.__dict__)
        if "_cache" in state:
            state["_cache"] = {}
        return state

    def methods(self, details: bool = False) -> dict:
        """``{name: kind}`` of every method that applies to this instance and is installed: the model's
        own methods whose ``applies`` holds, and the back-ends of every form it compiles to that accept
        the compiled instance (:meth:`solvers.Backend.refusal`).

        With ``details=True``: ``{name: {"kind", "options", "description"}}`` (:func:`method_details`),
        the options each method accepts beside ``time_limit``, ``seed``, ``threads`` and ``verbose``."""
        if details:
            return method_details(self)
        out: dict[str, str] = {}
        for form in self.forms():
            for b in accepting_backends(form, lambda form=form: self.compile(form)[0]):
                out.setdefault(b.name, b.kind)
        for mm in self.model_methods.values():
            if mm.applies is None or mm.applies(self):
                out[mm.name] = mm.kind
        return out

    def solve(self, method: str, **kwargs) -> Result:
        """Shorthand for ``solvers.solve(self, method, **kwargs)``."""
        return solve(self, method, **kwargs)


def method_details(model: "Model") -> dict[str, dict]:
    """``{name: {"kind", "options", "description"}}`` of the methods that apply to ``model``.

    ``options`` lists what the method accepts: the common :data:`solvers.solving.SOLVE_OPTIONS`, then
    its own keyword options (a trailing ``"..."`` when it also passes further options on, e.g. to HiGHS
    or to its inner tour method).

    Examples
    --------
    >>> from solvers.model import method_details
    >>> import formulations as F
    >>> p = F.SetCoverPlacement.from_sets([1.0, 2.0, 1.5], [[0, 1], [1, 2], [0, 2]])
    >>> method_details(p)["local-search"]["options"]
    ['time_limit', 'seed', 'threads', 'verbose', 'iterations', 'noise']
    """
    out = {}
    backends = {}
    for form in model.forms():
        for b in accepting_backends(form, lambda form=form: model.compile(form)[0]):
            backends.setdefault(b.name, b)
    for name, kind in model.methods().items():
        mm = model.model_methods.get(name)
        if mm is not None:
            fn, description = mm.function, mm.description
        else:
            b = backends[name]
            fn, description = b.load(), b.description
        named, open_ended = method_options(fn)
        out[name] = {"kind": kind, "options": list(SOLVE_OPTIONS) + named + (["..."] if open_ended else []),
                     "description": description}
    return out
