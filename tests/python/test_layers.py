"""The Python package's layers: its modules import one another without a cycle and without taking
another module's private names, and none grows past a size one can read.

The graph is read from the sources (ast), imports inside functions included, so that a lazy import
cannot hide a cycle; the package's own __init__ loads its modules by name on first use
(importlib), which is no import statement and no edge."""
from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = "visp_active"
ROOT = Path(__file__).resolve().parents[2] / "python" / PACKAGE
MAX_LINES = 600  # a module one reads whole: the size the layout keeps each concern under


def _module_name(path: Path) -> str:
    parts = path.relative_to(ROOT.parent).with_suffix("").parts
    return ".".join(parts[:-1] if parts[-1] == "__init__" else parts)


MODULES = {_module_name(p): p for p in sorted(ROOT.rglob("*.py"))}


def _is_package(name: str) -> bool:
    return MODULES[name].name == "__init__.py"


def _resolve(module: str, node: ast.ImportFrom) -> str:
    """The absolute name of what `from ... import` names as its source in `module`."""
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if _is_package(module) else module.split(".")[:-1]
    base = base[:len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _imports(module: str) -> list[tuple[str, str | None, int]]:
    """(imported module, the name taken from it or None, line) for each import in the module that
    reaches into the package, compiled extensions aside (they import nothing of ours)."""
    found = []
    for node in ast.walk(ast.parse(MODULES[module].read_text(), str(MODULES[module]))):
        if isinstance(node, ast.Import):
            found += [(a.name, None, node.lineno) for a in node.names if a.name.split(".")[0] == PACKAGE]
        elif isinstance(node, ast.ImportFrom):
            source = _resolve(module, node)
            if source.split(".")[0] != PACKAGE:
                continue
            for alias in node.names:
                submodule = f"{source}.{alias.name}"
                if submodule in MODULES or _is_extension(submodule):
                    found.append((submodule, None, node.lineno))
                else:
                    found.append((source, alias.name, node.lineno))
    return found


EXTENSIONS = {f"{PACKAGE}.{name}" for name in ("_core", "_recording", "_robots", "_vision", "_simulation", "_bench")}  # pybind11


def _is_extension(name: str) -> bool:
    return name in EXTENSIONS


def _graph() -> dict[str, set[str]]:
    return {m: {target for target, _, _ in _imports(m) if target in MODULES and target != m} for m in MODULES}


def _cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components of more than one module (Tarjan)."""
    index, low, stack, on_stack, found = {}, {}, [], set(), []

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
            component = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                component.append(w)
                if w == v:
                    break
            if len(component) > 1:
                found.append(sorted(component))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return found


def test_the_graph_reader_sees_what_it_must():
    """The reader is checked on the package's own facts before it is trusted: the cli's lazy import
    of the bench (inside a function) is an edge, and an edge to a module, not a name."""
    assert f"{PACKAGE}.bench" in _graph()[f"{PACKAGE}.cli"]
    assert len(MODULES) > 10


def test_the_cycle_finder_finds_a_cycle():
    assert _cycles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]
    assert _cycles({"a": {"b"}, "b": set()}) == []


def test_every_import_of_the_package_names_a_module_it_has():
    """A module moved to another layer leaves no import of its old place (which only fails when the
    function holding it runs)."""
    missing = [f"{MODULES[m].relative_to(ROOT.parent)}:{line}: {source}" for m in MODULES
               for source, _, line in _imports(m) if source not in MODULES and not _is_extension(source)]
    assert not missing, "imports of modules the package does not have:\n" + "\n".join(missing)


def test_no_module_imports_another_in_a_circle():
    cycles = _cycles(_graph())
    assert not cycles, "import cycles (imports inside functions count):\n" + "\n".join(" -> ".join(c) for c in cycles)


def test_no_module_takes_another_modules_private_names():
    """`from . import _io` (a private module) and its public names are fine; `_load_records` from
    another module is not: what two modules share is public in one of them."""
    taken = [f"{MODULES[m].relative_to(ROOT.parent)}:{line}: {name} from {source}"
             for m in MODULES for source, name, line in _imports(m)
             if name is not None and name.startswith("_") and not name.startswith("__") and source != m]
    assert not taken, "private names taken from another module:\n" + "\n".join(taken)


@pytest.mark.parametrize("module", sorted(MODULES))
def test_no_module_is_over_the_size_one_reads_whole(module):
    lines = len(MODULES[module].read_text().splitlines())
    assert lines <= MAX_LINES, f"{MODULES[module]} has {lines} lines (at most {MAX_LINES})"
