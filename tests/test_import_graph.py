"""The package layering, read from the source files: no import loops, dependencies one way.

Every ``.py`` file under ``vtts/``, ``studies/`` and ``surrogates/`` is a module; its
imports (module level, inside functions and ``if TYPE_CHECKING`` blocks alike: a
loop is a design fault whether or not Python happens to survive it) are parsed
with :mod:`ast`. ``from pkg import name`` is an edge to ``pkg.name`` if that is a
module of the tree, else to ``pkg``. Importing ``a.b.c`` is not counted as an
import of the packages ``a`` and ``a.b`` (Python runs their ``__init__`` first,
but that is not a dependency the importer chose).

Rules (README, "Layout"): no cycle; ``surrogates`` imports neither ``vtts`` nor
``studies``; ``vtts`` never imports ``studies`` (the command line, ``vtts.cli``
and the ``python -m vtts`` entry ``vtts.__main__``, may import everything);
nothing outside the command line imports ``vtts.cli``; no module over 600 lines.
"""

from __future__ import annotations

import ast
import subprocess
import sys
from collections import deque
from itertools import pairwise
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = ("vtts", "studies", "surrogates")
CLI = ("vtts.cli", "vtts.__main__")  # the top layer: may import everything
MAX_LINES = 600


def module_files(root: Path = ROOT) -> dict[str, Path]:
    """Module name → file, for every ``.py`` file of the packages."""
    out = {}
    for pkg in PACKAGES:
        for path in sorted((root / pkg).rglob("*.py")):
            parts = path.relative_to(root).with_suffix("").parts
            if parts[-1] == "__init__":
                parts = parts[:-1]
            out[".".join(parts)] = path
    return out


def _imported(node: ast.AST, module: str, is_package: bool, known: set[str]) -> list[str]:
    """Modules of the tree that one import statement names."""
    if isinstance(node, ast.Import):
        names = [alias.name for alias in node.names]
    else:
        if node.level:  # relative: from the module's package, up level − 1 more
            base = module.split(".") if is_package else module.split(".")[:-1]
            base = base[: len(base) - (node.level - 1)]
            pkg = ".".join(base + ([node.module] if node.module else []))
        else:
            pkg = node.module
        names = [f"{pkg}.{a.name}" if f"{pkg}.{a.name}" in known else pkg for a in node.names]
    out = []
    for name in names:
        while name and name not in known:  # `import numpy.linalg`, `import vtts.x.attr`
            name = name.rpartition(".")[0]
        if name:
            out.append(name)
    return out


def import_graph(root: Path = ROOT) -> dict[str, dict[str, int]]:
    """Module → {imported module of the tree: line of the first such import}."""
    files = module_files(root)
    known = set(files)
    graph: dict[str, dict[str, int]] = {}
    for module, path in files.items():
        edges: dict[str, int] = {}
        tree = ast.parse(path.read_text(), filename=str(path))
        for node in ast.walk(tree):
            if isinstance(node, (ast.Import, ast.ImportFrom)):
                is_package = path.name == "__init__.py"
                for target in _imported(node, module, is_package, known):
                    if target != module:
                        edges.setdefault(target, node.lineno)
        graph[module] = edges
    return graph


def cycles(graph: dict[str, dict[str, int]]) -> list[list[str]]:
    """Strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on_stack.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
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
            if len(comp) > 1:
                found.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return sorted(found)


def _loop_path(graph: dict[str, dict[str, int]], comp: list[str]) -> str:
    """The shortest closed import path through a component's first module, written
    ``module:line of its import of the next → … → module``."""
    members, start = set(comp), comp[0]
    parent: dict[str, str] = {}
    queue = deque([start])
    while queue and start not in parent:  # breadth first from start until back at it
        v = queue.popleft()
        for w in sorted(graph[v]):
            if w in members and w not in parent:
                parent[w] = v
                queue.append(w)
    path, v = [start], parent[start]
    while v != start:
        path.append(v)
        v = parent[v]
    path = [start] + path[::-1]
    return " → ".join(f"{a}:{graph[a][b]}" for a, b in pairwise(path)) + f" → {start}"


def _under(module: str, prefix: str) -> bool:
    return module == prefix or module.startswith(prefix + ".")


def _violations(graph, importer, imported) -> list[str]:
    return [
        f"{a} imports {b} (line {line})"
        for a, edges in sorted(graph.items())
        if importer(a)
        for b, line in sorted(edges.items())
        if imported(b)
    ]


@pytest.fixture(scope="module")
def graph():
    g = import_graph()
    assert {m.partition(".")[0] for m in g} == set(PACKAGES), "a package has no modules"
    return g


def test_no_import_cycle(graph):
    loops = cycles(graph)
    assert not loops, "import loops:\n" + "\n".join(
        f"among {', '.join(c)}: {_loop_path(graph, c)}" for c in loops
    )


def test_surrogates_import_neither_vtts_nor_studies(graph):
    bad = _violations(
        graph,
        lambda a: _under(a, "surrogates"),
        lambda b: _under(b, "vtts") or _under(b, "studies"),
    )
    assert not bad, "\n".join(bad)


def test_vtts_outside_the_command_line_never_imports_studies(graph):
    bad = _violations(
        graph,
        lambda a: _under(a, "vtts") and not any(_under(a, c) for c in CLI),
        lambda b: _under(b, "studies"),
    )
    assert not bad, "\n".join(bad)


def test_nothing_imports_the_command_line(graph):
    bad = _violations(
        graph,
        lambda a: not any(_under(a, c) for c in CLI),
        lambda b: _under(b, "vtts.cli"),
    )
    assert not bad, "\n".join(bad)


def test_no_module_over_600_lines():
    long = {
        str(path.relative_to(ROOT)): n
        for path in module_files().values()
        if (n := len(path.read_text().splitlines())) > MAX_LINES
    }
    assert not long, f"modules over {MAX_LINES} lines: {long}"


def test_the_graph_sees_relative_function_level_and_submodule_imports(tmp_path):
    """The parser itself: a loop made only of a relative import inside a function and
    a ``from pkg import submodule`` is found, and names the lines."""
    pkg = tmp_path / "vtts"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from . import b\n")
    (pkg / "b.py").write_text("import os\n\nfrom vtts import a\n")
    for other in PACKAGES[1:]:
        (tmp_path / other).mkdir()
        (tmp_path / other / "__init__.py").write_text("import vtts.a.f\n")
    g = import_graph(tmp_path)
    assert g["vtts.a"] == {"vtts.b": 2} and g["vtts.b"] == {"vtts.a": 3}
    assert g["studies"] == {"vtts.a": 1}  # `vtts.a.f` is an attribute: the module is vtts.a
    assert cycles(g) == [["vtts.a", "vtts.b"]]
    assert _loop_path(g, ["vtts.a", "vtts.b"]) == "vtts.a:2 → vtts.b:3 → vtts.a"


def test_the_package_and_the_command_line_parser_import_only_the_scenario():
    """Issue 12: ``import vtts`` and building the parser (``vtts --help``, and before a
    study starts its fork server) load neither numba, scipy, pandas nor the model;
    the model's names resolve on first use."""
    code = (
        "import sys, importlib, vtts\n"
        "importlib.import_module('vtts.cli.main').build_parser()\n"
        "heavy = ('numba', 'scipy', 'pandas', 'vtts.timeloop')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
        "from vtts import fatigue, run_pipeline\n"
        "assert run_pipeline.__module__ == 'vtts.pipeline' and fatigue.__name__ == 'vtts.fatigue'\n"
        "assert set(vtts.__all__) <= set(dir(vtts))\n"
        "assert all(getattr(vtts, name) is not None for name in vtts.__all__)\n"
        "try:\n"
        "    vtts.no_such_name\n"
        "except AttributeError as exc:\n"
        "    print(exc)\n"
    )
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True
    )
    assert done.stdout.splitlines() == ["[]", "module 'vtts' has no attribute 'no_such_name'"]
