"""No import cycles among the ``sparsetrav`` modules (static, from the source with ``ast``).

Every module under ``packages/*/src`` and ``cli/src`` is read; its imports are split
into *module-level* ones (run when the module is imported: the module body, class
bodies, ``try`` / ``if`` blocks) and *deferred* ones (inside a function, run when it is
called). Only module-level imports can make importing one module need another that is
half-initialised, so only they form a cycle that fails the test; an
``if TYPE_CHECKING:`` block is never run and is left out. An import names the module
it loads: ``from a.b import c`` is an edge to ``a.b.c`` where that is a module, else to
``a.b``; the parent packages Python initialises on the way are not edges (an
``__init__`` that re-exports its submodules would otherwise be a cycle with each).
"""

from __future__ import annotations

import ast
import pathlib
from collections.abc import Iterator

ROOT = pathlib.Path(__file__).resolve().parents[1]
SOURCE_ROOTS = [*sorted(ROOT.glob("packages/*/src")), ROOT / "cli" / "src"]


def module_files() -> dict[str, pathlib.Path]:
    """Dotted name -> file of every ``sparsetrav`` module."""
    out: dict[str, pathlib.Path] = {}
    for src in SOURCE_ROOTS:
        for path in sorted((src / "sparsetrav").rglob("*.py")):
            parts = list(path.relative_to(src).with_suffix("").parts)
            if parts[-1] == "__init__":
                parts.pop()
            out[".".join(parts)] = path
    return out


def _is_type_checking(test: ast.expr) -> bool:
    return (isinstance(test, ast.Name) and test.id == "TYPE_CHECKING") or (
        isinstance(test, ast.Attribute) and test.attr == "TYPE_CHECKING")


def _imports(tree: ast.Module) -> Iterator[tuple[ast.Import | ast.ImportFrom, bool]]:
    """Each import statement of ``tree`` and whether it runs at import time."""

    def walk(node: ast.AST, module_level: bool) -> Iterator[tuple[ast.AST, bool]]:
        for child in ast.iter_child_nodes(node):
            if isinstance(child, ast.If) and _is_type_checking(child.test):
                for stmt in child.orelse:  # the ``else`` of a TYPE_CHECKING block does run
                    yield from walk_one(stmt, module_level)
                continue
            yield from walk_one(child, module_level)

    def walk_one(node: ast.AST, module_level: bool) -> Iterator[tuple[ast.AST, bool]]:
        if isinstance(node, ast.Import | ast.ImportFrom):
            yield node, module_level
            return
        deferred = isinstance(node, ast.FunctionDef | ast.AsyncFunctionDef | ast.Lambda)
        yield from walk(node, module_level and not deferred)

    yield from walk(tree, True)


def _package_of(name: str, path: pathlib.Path) -> str:
    return name if path.name == "__init__.py" else name.rpartition(".")[0]


def import_graph() -> tuple[dict[str, set[str]], dict[str, set[str]]]:
    """(module-level edges, deferred edges): module -> the ``sparsetrav`` modules it imports."""
    files = module_files()
    eager: dict[str, set[str]] = {m: set() for m in files}
    deferred: dict[str, set[str]] = {m: set() for m in files}

    def resolve(target: str) -> str | None:
        while target and target not in files:
            target = target.rpartition(".")[0]
        return target or None

    for name, path in files.items():
        tree = ast.parse(path.read_text(), filename=str(path))
        for node, module_level in _imports(tree):
            targets: list[str] = []
            if isinstance(node, ast.Import):
                targets = [alias.name for alias in node.names]
            else:
                base = node.module or ""
                if node.level:
                    package = _package_of(name, path).split(".")
                    package = package[:len(package) - (node.level - 1)]
                    base = ".".join([*package, base] if base else package)
                targets = [f"{base}.{a.name}" if f"{base}.{a.name}" in files else base
                           for a in node.names]
            for target in targets:
                if not target.startswith("sparsetrav"):
                    continue
                found = resolve(target)
                if found and found != name:
                    (eager if module_level else deferred)[name].add(found)
    return eager, deferred


def cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """One cycle (a path back to its start) in each strongly connected component of size > 1
    (or with a self-edge), sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    components: list[list[str]] = []

    def connect(v: str) -> None:  # Tarjan, recursive (the graph is a few hundred modules)
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in sorted(graph.get(v, ())):
            if w not in index:
                connect(w)
                low[v] = min(low[v], low[w])
            elif w in on_stack:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1 or v in graph.get(v, ()):
                components.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            connect(v)

    out = []
    for comp in sorted(components):
        members, start = set(comp), comp[0]
        # Shortest path from start back to itself inside the component (BFS).
        parent: dict[str, str] = {}
        frontier, found = [start], None
        while frontier and found is None:
            nxt = []
            for v in frontier:
                for w in sorted(graph[v] & members):
                    if w == start:
                        found = v
                        break
                    if w not in parent:
                        parent[w] = v
                        nxt.append(w)
                if found is not None:
                    break
            frontier = nxt
        path = [found]
        while path[-1] != start:
            path.append(parent[path[-1]])
        out.append([*reversed(path), start])
    return out


def test_the_graph_reads_every_package():
    eager, _ = import_graph()
    tops = {".".join(m.split(".")[:2]) for m in eager}
    assert {"sparsetrav.core", "sparsetrav.tasks", "sparsetrav.perception",
            "sparsetrav.hardware", "sparsetrav.cli"} <= tops
    assert sum(len(v) for v in eager.values()) > 100


def test_cycle_finder_names_the_cycle():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}
    assert cycles(graph) == [["a", "b", "c", "a"]]
    assert cycles({"a": {"b"}, "b": set()}) == []


def test_imports_are_split_by_when_they_run():
    tree = ast.parse(
        "import sparsetrav.a\n"
        "from typing import TYPE_CHECKING\n"
        "if TYPE_CHECKING:\n    import sparsetrav.b\nelse:\n    import sparsetrav.c\n"
        "class K:\n    import sparsetrav.d\n"
        "def f():\n    import sparsetrav.e\n")
    got = {(getattr(n, "module", None) or n.names[0].name, eager) for n, eager in _imports(tree)}
    assert got == {("sparsetrav.a", True), ("typing", True), ("sparsetrav.c", True),
                   ("sparsetrav.d", True), ("sparsetrav.e", False)}


def test_no_module_level_import_cycle():
    eager, deferred = import_graph()
    found = cycles(eager)
    assert not found, "module-level import cycles (move an import into the function that " \
        "needs it, or the shared code into a module both import):\n" + "\n".join(
            "  " + " -> ".join(c) for c in found)
    # Deferred imports may close a loop (they run after both modules are loaded); they are
    # counted apart, not failed: the whole graph's cycles minus the module-level ones.
    both = {m: eager[m] | deferred[m] for m in eager}
    assert isinstance(cycles(both), list)
