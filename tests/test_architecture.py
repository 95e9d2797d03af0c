"""The architecture rules of DESIGN.md, checked by parsing the source (no module is imported).

* layers, one way: ``solvers`` never imports ``formulations`` or ``instances``; ``instances`` imports at
  most ``solvers.forms``; inside ``formulations``: common → geometry / uncertainty → som → the families →
  the package's own ``__init__`` → app;
* no import cycle between modules, function-local imports included;
* no underscore name imported from another module of the project;
* a project module is imported at module level only (function-local imports are for optional native
  packages);
* a back-end never imports another back-end (what several share lives in ``backends/_shared.py``);
* files under 600 lines, classes under 300 (a short allow-list, each with its reason).
"""

from __future__ import annotations

import ast
from dataclasses import dataclass, field
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PACKAGES = ("formulations", "solvers", "instances")

MAX_FILE_LINES = 600
MAX_CLASS_LINES = 300

#: files allowed over MAX_FILE_LINES, with the reason
FILE_ALLOW: dict[str, str] = {}

#: classes allowed over MAX_CLASS_LINES, with the reason
CLASS_ALLOW = {
    "formulations/landmark_selection/model.py:LandmarkSelection": "the model's validation, window geometry and "
    "verify() of schedules and certificates belong together; its methods are in their own modules",
    "formulations/geometry/polygon_map.py:PolygonMap": "the map's validation, readers, transforms and plots are "
    "its whole public face (312 lines); the geometry built on it lives in the other geometry modules",
    "solvers/tours/routes.py:RouteSearch": "the inter-route neighbourhoods price moves on one shared state "
    "(extended matrix, sentinel end, acceptance rule); split, each piece would need that state passed around",
}

#: rank of each part of ``formulations``; a module may import only modules of equal or lower rank
FORMULATIONS_RANKS = {"common": 0, "geometry": 1, "uncertainty": 1, "som": 2, "__init__": 4, "app": 5}
FAMILY_RANK = 3


@dataclass
class Module:
    name: str
    path: Path
    is_package: bool
    tree: ast.Module
    imports: list[tuple[str, str | None, int, bool]] = field(default_factory=list)  # (module, name, line, local)


def _module_name(path: Path) -> str:
    rel = path.relative_to(ROOT).with_suffix("")
    parts = list(rel.parts)
    if parts[-1] == "__init__":
        parts = parts[:-1]
    return ".".join(parts)


def _load() -> dict[str, Module]:
    mods: dict[str, Module] = {}
    for pkg in PACKAGES:
        for path in sorted((ROOT / pkg).rglob("*.py")):
            name = _module_name(path)
            mods[name] = Module(name, path, path.name == "__init__.py", ast.parse(path.read_text(), str(path)))
    for mod in mods.values():
        local_nodes = {id(n) for fn in ast.walk(mod.tree) if isinstance(fn, (ast.FunctionDef, ast.AsyncFunctionDef))
                       for n in ast.walk(fn) if isinstance(n, (ast.Import, ast.ImportFrom))}
        for node in ast.walk(mod.tree):
            local = id(node) in local_nodes
            if isinstance(node, ast.Import):
                for alias in node.names:
                    if alias.name.split(".")[0] in PACKAGES:
                        mod.imports.append((_existing(alias.name, mods), None, node.lineno, local))
            elif isinstance(node, ast.ImportFrom):
                base = _absolute(mod, node)
                if base is None or base.split(".")[0] not in PACKAGES:
                    continue
                for alias in node.names:
                    full = f"{base}.{alias.name}"
                    if full in mods:  # ``from pkg import submodule``
                        mod.imports.append((full, None, node.lineno, local))
                    else:
                        mod.imports.append((_existing(base, mods), alias.name, node.lineno, local))
    return mods


def _absolute(mod: Module, node: ast.ImportFrom) -> str | None:
    if not node.level:
        return node.module
    parts = mod.name.split(".") if mod.is_package else mod.name.split(".")[:-1]
    if node.level > 1:
        parts = parts[: len(parts) - (node.level - 1)]
    return ".".join(parts + ([node.module] if node.module else []))


def _existing(name: str, mods) -> str:
    while name not in mods and "." in name:
        name = name.rsplit(".", 1)[0]
    return name


MODULES = _load()


def _edges():
    return {m.name: {t for t, _, _, _ in m.imports if t != m.name} for m in MODULES.values()}


def _rank(name: str) -> float:
    parts = name.split(".")
    if parts[0] != "formulations":
        return -1
    if len(parts) == 1:
        return FORMULATIONS_RANKS["__init__"]
    return FORMULATIONS_RANKS.get(parts[1], FAMILY_RANK)


def test_the_source_was_found():
    assert len(MODULES) > 50 and "solvers.solving" in MODULES and "formulations.app.cli" in MODULES


def test_layers_point_one_way():
    bad = []
    for mod in MODULES.values():
        top = mod.name.split(".")[0]
        for target, _, line, _ in mod.imports:
            ttop = target.split(".")[0]
            if top == "solvers" and ttop in ("formulations", "instances"):
                bad.append(f"{mod.path.relative_to(ROOT)}:{line} solvers imports {target}")
            elif top == "instances" and ttop == "formulations":
                bad.append(f"{mod.path.relative_to(ROOT)}:{line} instances imports {target}")
            elif top == "instances" and ttop == "solvers" and not (target == "solvers.forms"
                                                                   or target.startswith("solvers.forms.")):
                bad.append(f"{mod.path.relative_to(ROOT)}:{line} instances imports {target} (only solvers.forms)")
            elif top == "formulations" and ttop == "formulations" and _rank(target) > _rank(mod.name):
                bad.append(f"{mod.path.relative_to(ROOT)}:{line} {mod.name} imports the higher layer {target}")
    assert not bad, "imports against the layers:\n" + "\n".join(bad)


def test_no_import_cycles():
    edges = _edges()
    index, low, stack, on, cycles, counter = {}, {}, [], set(), [], [0]

    def visit(v):  # Tarjan's strongly connected components, iteratively deep enough for this graph
        index[v] = low[v] = counter[0]
        counter[0] += 1
        stack.append(v)
        on.add(v)
        for w in edges.get(v, ()):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                cycles.append(sorted(comp))

    for v in sorted(edges):
        if v not in index:
            visit(v)
    assert not cycles, "import cycles (function-local imports included):\n" + "\n".join(map(str, cycles))


def test_no_private_names_across_modules():
    bad = [f"{m.path.relative_to(ROOT)}:{line} imports {name} from {target}"
           for m in MODULES.values() for target, name, line, _ in m.imports
           if name and name.startswith("_") and not name.startswith("__") and target != m.name]
    assert not bad, "\n".join(bad)


def test_project_modules_are_imported_at_module_level():
    bad = [f"{m.path.relative_to(ROOT)}:{line} imports {target} inside a function"
           for m in MODULES.values() for target, _, line, local in m.imports if local]
    assert not bad, "\n".join(bad)


def test_no_back_end_imports_another():
    def is_backend(name):
        return name.startswith("solvers.backends.") and not name.rsplit(".", 1)[1].startswith("_")

    bad = [f"{m.path.relative_to(ROOT)}:{line} imports {target}" for m in MODULES.values() if is_backend(m.name)
           for target, _, line, _ in m.imports if is_backend(target) and target != m.name]
    assert not bad, "\n".join(bad)


def test_files_and_classes_stay_short():
    bad = []
    for m in MODULES.values():
        rel = str(m.path.relative_to(ROOT))
        n = len(m.path.read_text().splitlines())
        if n > MAX_FILE_LINES and rel not in FILE_ALLOW:
            bad.append(f"{rel}: {n} lines > {MAX_FILE_LINES}")
        for node in m.tree.body:
            if isinstance(node, ast.ClassDef):
                size = node.end_lineno - node.lineno + 1
                if size > MAX_CLASS_LINES and f"{rel}:{node.name}" not in CLASS_ALLOW:
                    bad.append(f"{rel}: class {node.name} has {size} lines > {MAX_CLASS_LINES}")
    assert not bad, "\n".join(bad)


@pytest.mark.parametrize("entry", sorted(FILE_ALLOW) + sorted(CLASS_ALLOW))
def test_allow_list_entries_still_exist_and_are_needed(entry):
    path, _, cls = entry.partition(":")
    mod = MODULES[_module_name(ROOT / path)]
    if not cls:
        assert len(mod.path.read_text().splitlines()) > MAX_FILE_LINES, f"{entry} is short now: drop it"
        return
    node = next(n for n in mod.tree.body if isinstance(n, ast.ClassDef) and n.name == cls)
    assert node.end_lineno - node.lineno + 1 > MAX_CLASS_LINES, f"{entry} is short now: drop it"
