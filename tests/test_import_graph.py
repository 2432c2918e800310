"""The package's import graph has no cycle.

Every ``import`` and ``from ... import`` counts: at module level, inside functions and
under ``if TYPE_CHECKING:``. Importing ``a.b.c`` imports the packages ``a`` and ``a.b``
too, so it is an edge to their ``__init__`` as well; a package's ``__init__`` importing its
own modules is not a cycle (a module is never given an edge to a package that contains it).
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

PACKAGE = Path(__file__).resolve().parents[1] / "src" / "bidemosyn"


def _modules(root: Path) -> dict[str, tuple[Path, bool]]:
    """Dotted module name -> (file, is a package's ``__init__``)."""
    out = {}
    for path in root.rglob("*.py"):
        parts = list(path.relative_to(root.parent).with_suffix("").parts)
        is_pkg = parts[-1] == "__init__"
        out[".".join(parts[:-1] if is_pkg else parts)] = (path, is_pkg)
    return out


def _imported(node: ast.AST, module: str, is_pkg: bool) -> list[str]:
    """The dotted names an import statement names, absolute."""
    if isinstance(node, ast.Import):
        return [a.name for a in node.names]
    assert isinstance(node, ast.ImportFrom)
    if node.level:
        base = module.split(".") if is_pkg else module.split(".")[:-1]
        base = base[: len(base) - (node.level - 1)]
        target = ".".join(base + ([node.module] if node.module else []))
    else:
        target = node.module or ""
    return [target] + [f"{target}.{a.name}" for a in node.names]


def import_graph(root: Path = PACKAGE) -> dict[str, set[str]]:
    """Module -> the package's modules it imports (every import statement anywhere in it)."""
    mods = _modules(root)

    def resolve(name: str) -> str | None:
        while name and name not in mods:
            name = name.rpartition(".")[0]
        return name or None

    graph: dict[str, set[str]] = {m: set() for m in mods}
    for module, (path, is_pkg) in mods.items():
        for node in ast.walk(ast.parse(path.read_text(), str(path))):
            if not isinstance(node, (ast.Import, ast.ImportFrom)):
                continue
            for name in _imported(node, module, is_pkg):
                target = resolve(name) if name.split(".")[0] == root.name else None
                if target is None or target == module:
                    continue
                parts = target.split(".")
                for i in range(1, len(parts) + 1):  # the packages above it run their __init__ too
                    pkg = ".".join(parts[:i])
                    if pkg in mods and pkg != module and not module.startswith(pkg + "."):
                        graph[module].add(pkg)
    return graph


def find_cycles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected components with more than one module (Tarjan), each sorted."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    out: list[list[str]] = []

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
            comp = []
            while True:
                w = stack.pop()
                on_stack.discard(w)
                comp.append(w)
                if w == v:
                    break
            if len(comp) > 1:
                out.append(sorted(comp))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_the_package_has_no_import_cycle():
    cycles = find_cycles(import_graph())
    assert not cycles, "import cycles:\n" + "\n".join(" <-> ".join(c) for c in cycles)


def _write(tmp: Path, files: dict[str, str]) -> Path:
    for rel, text in files.items():
        p = tmp / "pkg" / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)
    return tmp / "pkg"


@pytest.mark.parametrize("b_imports_a", [
    "from .a import x\n",                                             # module level
    "def f():\n    from .a import x\n",                               # inside a function
    "from typing import TYPE_CHECKING\nif TYPE_CHECKING:\n    from .a import x\n",  # typing only
    "import pkg.a\n",                                                  # absolute
])
def test_a_cycle_is_found_wherever_its_import_stands(tmp_path, b_imports_a):
    root = _write(tmp_path, {"__init__.py": "", "a.py": "from .b import y\n", "b.py": b_imports_a})
    assert find_cycles(import_graph(root)) == [["pkg.a", "pkg.b"]]


def test_an_import_of_a_package_is_an_import_of_its_init(tmp_path):
    root = _write(tmp_path, {"__init__.py": "", "s/__init__.py": "from .m import y\n", "s/m.py": "",
                             "t.py": "from .s.m import y\n", "s/n.py": "from ..t import z\n"})
    assert find_cycles(import_graph(root)) == []  # s/__init__ -> s.m only
    (root / "s" / "__init__.py").write_text("from .n import w\n")  # s/__init__ -> s.n -> t -> s
    assert find_cycles(import_graph(root)) == [["pkg.s", "pkg.s.n", "pkg.t"]]
