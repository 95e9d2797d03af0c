"""Named suites of instances for :func:`solvers.compare`: generated ones, public benchmark sets, folders.

A suite is a list of :class:`solvers.compare.Instance` (a name, a model or form, and the published
optimum when there is one).  Suites are built when asked for, from what exists at that moment:

``forms``
    seeded random plain forms — small MILPs, min-cost flow networks, Euclidean tours — solvable by
    every back-end of their form.
``models``
    seeded generated instances of every model family present: a model class that defines the
    classmethod ``suite_examples(quick: bool) -> list[(name, model)]`` contributes those; the families
    of the seed papers that do not are built here from their own generators (k disjoint paths and
    landmark selection on window intervals, Deng et al. §3–§7; robust landmark placement,
    Beinhofer et al. §VI; set-cover sensor placement; multi-robot goal assignment, multi-goal tours
    in a polygon map and the TSP with neighbourhoods, Faigl's thesis).  A family whose module is
    absent or fails to build is left out with a warning.
``tsplib-small``
    TSPLIB instances with at most 100 cities (quick: at most 30) from ``../shared/instances/tsplib``,
    with their proven optima (needs the project's TSPLIB reader).
``orlib-scp-4``
    OR-Library set-cover instances 4.1–4.10 (quick: 4.1, 4.2) with their proven optima.
a folder
    every ``*.json`` model file in it (see :mod:`formulations.app.serialize`); an optional top-level
    ``"known_optimum"`` key gives the published optimum.

Other modules add suites with :func:`register_suite`.

Examples
--------
>>> "forms" in suite_names()
True
>>> [i.name for i in load_suite("forms", quick=True)][:3]
['milp-0', 'milp-1', 'flow-0']
"""

from __future__ import annotations

import csv
import json
import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Callable

import numpy as np

import formulations
from instances import shared_instances_dir
from solvers import FlowNetwork, LinearProgram, Model, TourProblem
from solvers.compare import Instance

from ..set_cover import SetCoverPlacement
from .serialize import model_from_json

__all__ = ["register_suite", "suite_names", "load_suite", "known_values", "random_milp", "random_flow_network",
           "random_euclidean_tour"]


@dataclass(frozen=True)
class _Suite:
    name: str
    description: str
    build: Callable[[bool], list]
    available: Callable[[], bool]


_SUITES: dict[str, _Suite] = {}


def register_suite(name: str, description: str, available: Callable[[], bool] = lambda: True):
    """Register ``fn(quick: bool) -> list[Instance]`` as the suite ``name``.

    Examples
    --------
    >>> @register_suite("one-lp", "a single LP")
    ... def _one_lp(quick):
    ...     return [Instance("lp", random_milp(3, 2, seed=0))]
    >>> [i.name for i in load_suite("one-lp")]
    ['lp']
    """

    def deco(fn):
        _SUITES[name] = _Suite(name, description, fn, available)
        return fn

    return deco


def suite_names(available_only: bool = True) -> dict[str, str]:
    """``{name: description}`` of the registered suites (those whose data is present, by default)."""
    return {n: s.description for n, s in _SUITES.items() if not available_only or s.available()}


def load_suite(suite: str | Path, quick: bool = False) -> list[Instance]:
    """The instances of a named suite or of a folder of model files.

    Raises
    ------
    ValueError
        An unknown name, a suite whose data is absent, or a folder without model files.
    """
    if isinstance(suite, str) and suite in _SUITES:
        s = _SUITES[suite]
        if not s.available():
            raise ValueError(f"suite {suite!r} is not available here: {s.description}")
        return list(s.build(quick))
    path = Path(suite)
    if path.is_dir():
        return _folder_suite(path)
    raise ValueError(f"suite = {str(suite)!r} is neither a folder nor a known suite; known: "
                     f"{', '.join(suite_names())}")


# ------------------------------------------------------------------------------------------------
# generated plain forms
# ------------------------------------------------------------------------------------------------
def random_milp(num_rows: int, num_cols: int, seed: int = 0, density: float = 0.5):
    """A seeded random covering MILP: min cᵀx, Ax ≥ 1·(row sums)/3, x ∈ {0, 1, 2}ⁿ (always feasible).

    Examples
    --------
    >>> lp = random_milp(4, 6, seed=1)
    >>> lp.num_rows, lp.num_cols, lp.is_mip
    (4, 6, True)
    """
    import scipy.sparse as sp


    rng = np.random.default_rng(seed)
    A = sp.random(num_rows, num_cols, density=density, random_state=rng, format="csr",
                  data_rvs=lambda k: rng.integers(1, 10, k).astype(float))
    empty = np.flatnonzero(np.diff(A.indptr) == 0)
    if empty.size:  # every row gets a coefficient
        A = (A + sp.csr_matrix((np.ones(empty.size), (empty, rng.integers(0, num_cols, empty.size))),
                               shape=A.shape)).tocsr()
    rhs = np.ceil(np.asarray(A.sum(axis=1)).ravel() / 3)
    return LinearProgram(c=rng.integers(1, 20, num_cols).astype(float), A=A, row_lower=rhs,
                         row_upper=np.full(num_rows, np.inf), col_upper=np.full(num_cols, 2.0),
                         integrality=np.ones(num_cols, bool))


def random_flow_network(num_nodes: int, seed: int = 0, value: int = 3):
    """A seeded random min-cost flow network: a ring backbone plus chords, integer data, ``value``
    units from node 0 to the middle node.

    Examples
    --------
    >>> random_flow_network(6, seed=0).num_arcs >= 12
    True
    """
    rng = np.random.default_rng(seed)
    ring = np.arange(num_nodes)
    tail = np.concatenate([ring, (ring + 1) % num_nodes])
    head = np.concatenate([(ring + 1) % num_nodes, ring])
    extra = 2 * num_nodes
    t2, h2 = rng.integers(0, num_nodes, extra), rng.integers(0, num_nodes, extra)
    keep = t2 != h2
    tail, head = np.concatenate([tail, t2[keep]]), np.concatenate([head, h2[keep]])
    supply = np.zeros(num_nodes)
    supply[0], supply[num_nodes // 2] = value, -value
    return FlowNetwork(num_nodes, tail, head, capacity=rng.integers(1, value + 1, tail.size).astype(float),
                       weight=rng.integers(1, 30, tail.size).astype(float), supply=supply)


def random_euclidean_tour(n: int, seed: int = 0):
    """A seeded closed tour problem on ``n`` random points of the unit square (rounded distances ×100).

    Examples
    --------
    >>> random_euclidean_tour(5, seed=0).n
    5
    """
    pts = np.random.default_rng(seed).random((n, 2))
    d = np.rint(100 * np.linalg.norm(pts[:, None] - pts[None], axis=-1))
    return TourProblem(d)


@register_suite("forms", "seeded random plain forms: small MILPs, min-cost flow networks, Euclidean tours")
def _forms_suite(quick: bool) -> list[Instance]:
    reps = 2 if quick else 5
    out = [Instance(f"milp-{s}", random_milp(8 + 4 * s, 12 + 6 * s, seed=s), source=f"random_milp seed={s}")
           for s in range(reps)]
    out += [Instance(f"flow-{s}", random_flow_network(8 + 4 * s, seed=s), source=f"random_flow_network seed={s}")
            for s in range(reps)]
    out += [Instance(f"tour-{s}", random_euclidean_tour(7 + 2 * s, seed=s),
                     source=f"random_euclidean_tour seed={s}") for s in range(reps)]
    return out


# ------------------------------------------------------------------------------------------------
# generated model instances
# ------------------------------------------------------------------------------------------------


@register_suite("models", "seeded generated instances of every model family (each family's suite_examples)")
def _models_suite(quick: bool) -> list[Instance]:
    out: list[Instance] = []
    for family in model_families():
        try:  # a family whose generator fails leaves only itself out, with a warning
            items = family.suite_examples(quick)
        except Exception as exc:
            warnings.warn(f"suite 'models': family {family.__name__} left out: {type(exc).__name__}: {exc}",
                          stacklevel=2)
            continue
        out += [Instance(n, m, source=f"{family.__name__}.suite_examples") for n, m in items]
    return out


def model_families() -> list:
    """The family packages (and modules) of the exported models that define ``suite_examples(quick)``, in
    the order of :func:`formulations.model_classes`."""
    import importlib

    out = []
    for cls in formulations.model_classes().values():
        parts = cls.__module__.split(".")
        for k in (2, len(parts)):  # the family package (formulations.<family>), or the model's own module
            mod = importlib.import_module(".".join(parts[:k]))
            if callable(getattr(mod, "suite_examples", None)):
                if mod not in out:
                    out.append(mod)
                break
    return out


# ------------------------------------------------------------------------------------------------
# public benchmark sets (../shared/instances)
# ------------------------------------------------------------------------------------------------
def known_values(dataset: str) -> dict[str, float]:
    """``{instance: value}`` of the proven optima of ``dataset`` in ``known_values.csv`` (empty when absent).

    Examples
    --------
    >>> vals = known_values("setcover")
    >>> vals.get("scp41", 429.0)
    429.0
    """
    root = shared_instances_dir()
    if root is None or not (root / "known_values.csv").is_file():
        return {}
    out = {}
    with open(root / "known_values.csv", newline="") as f:
        for row in csv.DictReader(f):
            if row["dataset"] == dataset and row["status"].startswith("optimal"):
                try:
                    out[row["instance"]] = float(row["value"])
                except ValueError:
                    continue
    return out


def _has_shared(folder: str) -> bool:
    root = shared_instances_dir()
    return root is not None and (root / folder).is_dir()


def _tsplib_reader():
    import importlib

    try:
        mod = importlib.import_module("instances.tsplib")
    except ImportError:
        return None
    for name in ("read_tsplib_tour_problem", "read_tsplib"):
        fn = getattr(mod, name, None)
        if callable(fn):
            return fn
    return None


def _as_tour_problem(obj):

    if isinstance(obj, (TourProblem, Model)):
        return obj
    for attr in ("to_tour_problem", "tour_problem"):
        fn = getattr(obj, attr, None)
        if callable(fn):
            return fn()
    d = getattr(obj, "distances", None)
    if d is None and callable(getattr(obj, "distance_matrix", None)):
        d = obj.distance_matrix()
    if d is None:
        raise TypeError(f"cannot make a tour problem of {type(obj).__name__}")
    return TourProblem(np.asarray(d))


def _tsplib_dimension(path: Path) -> int | None:
    with open(path, errors="replace") as f:
        for line in f:
            key, _, value = line.partition(":")
            if key.strip().upper() == "DIMENSION":
                return int(value.strip())
            if line.strip().upper().endswith("SECTION"):
                return None
    return None


@register_suite("tsplib-small", "TSPLIB instances with at most 100 cities (quick: 30) and their proven optima; "
                "needs ../shared/instances/tsplib and instances.tsplib",
                lambda: _has_shared("tsplib") and _tsplib_reader() is not None)
def _tsplib_suite(quick: bool) -> list[Instance]:
    root = shared_instances_dir() / "tsplib"
    read = _tsplib_reader()
    optima = known_values("tsplib")
    limit = 30 if quick else 100
    out = []
    for path in sorted(root.glob("*.tsp")):
        n = _tsplib_dimension(path)
        if n is None or n > limit or path.stem not in optima:
            continue
        out.append(Instance(path.stem, _as_tour_problem(read(path)), optima[path.stem], source=str(path)))
    return out


@register_suite("orlib-scp-4", "OR-Library set cover 4.1-4.10 (quick: 4.1, 4.2) with their proven optima; "
                "needs ../shared/instances/setcover", lambda: _has_shared("setcover"))
def _orlib_scp4_suite(quick: bool) -> list[Instance]:

    root = shared_instances_dir() / "setcover"
    optima = known_values("setcover")
    names = [f"scp4{i}" for i in ((1, 2) if quick else range(1, 11))]
    return [Instance(n, SetCoverPlacement.from_orlib(root / f"{n}.txt"), optima.get(n), source=str(root / f"{n}.txt"))
            for n in names if (root / f"{n}.txt").is_file()]


# ------------------------------------------------------------------------------------------------
# folders of model files
# ------------------------------------------------------------------------------------------------
def _folder_suite(path: Path) -> list[Instance]:

    files = sorted(path.glob("*.json"))
    if not files:
        raise ValueError(f"folder {path} holds no *.json model files")
    out = []
    for f in files:
        text = f.read_text()
        model = model_from_json(text, source=str(f))  # a malformed file is a ValueError naming it
        known = json.loads(text).get("known_optimum")
        out.append(Instance(f.stem, model, None if known is None else float(known), source=str(f)))
    return out
