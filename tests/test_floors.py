"""The floors of the house, read from the real imports of every module (at the top and inside
functions): errors/resources -> lang -> robot -> session -> viewer -> kernel/cli. A module imports
only from its own floor or below, and no modules import each other, directly or round a longer
circle."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "jointlang_kernel"
ROOT = PACKAGE.name

FLOOR_NAMES = ("errors/resources", "lang", "robot", "session", "viewer", "kernel/cli")

#: The floor of every module: a subpackage's name covers its modules, a module's name covers itself.
FLOORS = {
    f"{ROOT}.errors": 0, f"{ROOT}.resources": 0, f"{ROOT}.files": 0, f"{ROOT}.student": 0, f"{ROOT}._version": 0, f"{ROOT}.pacing": 0, f"{ROOT}.deferred": 0, f"{ROOT}.viewer.markup": 0, f"{ROOT}.shared_cache": 0,
    f"{ROOT}.lang": 1,
    f"{ROOT}.robot": 2,
    f"{ROOT}.session": 3,
    f"{ROOT}.viewer": 4,
    f"{ROOT}.kernel": 5, f"{ROOT}.cli": 5, f"{ROOT}.ipython": 5, f"{ROOT}.prebuild": 5, f"{ROOT}.server": 5, f"{ROOT}.__main__": 5, ROOT: 5,
}


def _modules() -> dict[str, Path]:
    found = {}
    for path in sorted(PACKAGE.rglob("*.py")):
        parts = path.relative_to(PACKAGE.parent).with_suffix("").parts
        found[".".join(parts[:-1] if parts[-1] == "__init__" else parts)] = path
    return found


MODULES = _modules()


def floor(module: str) -> int | None:
    """The floor of ``module``: its own entry, else its nearest package's (the package root only by name)."""
    name = module
    while name != ROOT:
        if name in FLOORS:
            return FLOORS[name]
        name = name.rpartition(".")[0]
    return FLOORS[ROOT] if module == ROOT else None


def imports_of(module: str) -> set[str]:
    """The package's modules ``module`` imports, wherever the import statement stands."""
    path = MODULES[module]
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]
    found = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"), str(path))):
        if isinstance(node, ast.Import):
            names = [a.name for a in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                anchor = package.split(".")[: len(package.split(".")) - (node.level - 1)]
                base = ".".join(anchor + ([base] if base else []))
            names = [f"{base}.{a.name}" if f"{base}.{a.name}" in MODULES else base for a in node.names]
        else:
            continue
        for name in names:
            while name and name not in MODULES:   # `import a.b.c` of a module a.b: the module
                name = name.rpartition(".")[0]
            if name and name != module:
                found.add(name)
    return found


GRAPH = {module: imports_of(module) for module in MODULES}


def test_every_module_imports_only_from_its_floor_or_below():
    assert [m for m in MODULES if floor(m) is None] == [], "give the new module a floor in FLOORS"
    wrong = [f"{m} ({FLOOR_NAMES[floor(m)]}) imports {o} ({FLOOR_NAMES[floor(o)]})"
             for m, found in GRAPH.items() for o in sorted(found) if floor(o) > floor(m)]
    assert wrong == []


def test_no_two_modules_import_each_other():
    pairs = sorted({tuple(sorted((m, o))) for m, found in GRAPH.items() for o in found if m in GRAPH[o]})
    assert pairs == []


def circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    groups = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph[v]):
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                groups.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return groups


def test_the_imports_go_round_no_circle():
    assert circles(GRAPH) == []
    assert circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]  # the check sees one
