"""The documentation matches the code.

- Every module of ``src/bidemosyn`` is named in ``docs/architecture.md`` by its path inside the
  package, without ``.py`` and in backticks (``align/recombine``, root modules as ``errors``);
  and every such path in the first column of one of its tables is a module or package that
  exists. The module list is read from the source tree when the test runs.
- ``docs/results.md`` stays short.
- No page reads like a diary.
- Every ``from bidemosyn... import ...`` / ``import bidemosyn...`` in a code block of a page
  imports, and every dotted ``bidemosyn.x.y`` a page names resolves (``CHANGELOG.md`` names
  old paths on purpose and is left out of that check).
"""

from __future__ import annotations

import importlib
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
PACKAGE = ROOT / "src" / "bidemosyn"
DOCS = ROOT / "docs"
ARCHITECTURE = DOCS / "architecture.md"
PAGES = sorted(DOCS.glob("*.md")) + [ROOT / "README.md"] + sorted(ROOT.glob("CHANGELOG.md"))


def package_modules() -> list[str]:
    """Every module of the package as a path inside it: ``align/recombine``, ``errors``."""
    out = []
    for path in PACKAGE.rglob("*.py"):
        if path.name in ("__init__.py", "__main__.py"):
            continue
        out.append(path.relative_to(PACKAGE).with_suffix("").as_posix())
    return sorted(out)


def _table_names(text: str) -> set[str]:
    """The backticked names in the first column of every table row."""
    names = set()
    for line in text.splitlines():
        if not line.startswith("|") or set(line) <= set("|-: "):
            continue
        first = line.split("|")[1]
        names.update(re.findall(r"`([^`]+)`", first))
    return names


def test_the_module_list_is_not_empty():
    mods = package_modules()
    assert "geometry" in mods and "align/recombine" in mods


@pytest.mark.parametrize("module", package_modules())
def test_every_module_is_named_in_the_architecture_page(module):
    text = ARCHITECTURE.read_text()
    assert f"`{module}`" in text, f"docs/architecture.md does not name `{module}`"


def test_every_module_the_architecture_page_lists_exists():
    mods = set(package_modules())
    missing = []
    for name in sorted(_table_names(ARCHITECTURE.read_text())):
        if name.endswith("/"):  # a package folder, described as a whole; its modules are checked above
            continue
        if name not in mods:
            missing.append(name)
    assert not missing, f"docs/architecture.md lists modules that do not exist: {missing}"


def test_results_page_is_short():
    n = len((DOCS / "results.md").read_text().splitlines())
    assert n < 400, f"docs/results.md has {n} lines"


DIARY = re.compile(r"[Ss]ession [0-9]|\bhelpers?\b|\bthe lead\b|/tmp/")


@pytest.mark.parametrize("page", PAGES, ids=lambda p: p.name)
def test_no_page_reads_like_a_diary(page):
    hits = [f"{page.name}:{i}: {line.strip()}" for i, line in enumerate(page.read_text().splitlines(), 1)
            if DIARY.search(line)]
    assert not hits, "diary words:\n" + "\n".join(hits)


def _code_blocks(text: str) -> list[str]:
    return re.findall(r"^```[^\n]*\n(.*?)^```", text, flags=re.S | re.M)


def _imports(block: str) -> list[str]:
    """The ``bidemosyn`` import statements of a code block, continuation lines joined."""
    out = []
    lines = block.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i].split("#")[0].rstrip()
        if re.match(r"\s*(from bidemosyn[\w.]* import |import bidemosyn)", line):
            stmt = line.strip()
            while stmt.count("(") > stmt.count(")") and i + 1 < len(lines):
                i += 1
                stmt += " " + lines[i].split("#")[0].strip()
            out.append(stmt)
        i += 1
    return out


DOC_IMPORTS = sorted({(p.name, s) for p in PAGES for b in _code_blocks(p.read_text()) for s in _imports(b)})


def test_the_pages_show_imports():
    assert len(DOC_IMPORTS) >= 5


@pytest.mark.parametrize("page,statement", DOC_IMPORTS)
def test_every_import_in_the_docs_works(page, statement):
    exec(compile(statement, page, "exec"), {})


DOTTED = re.compile(r"\bbidemosyn(?:\.[A-Za-z_]\w*)+")


def _resolves(name: str) -> bool:
    """A dotted name is a module, or an attribute chain below the longest importable module."""
    parts = name.split(".")
    for i in range(len(parts), 0, -1):
        try:
            obj = importlib.import_module(".".join(parts[:i]))
        except ModuleNotFoundError:
            continue
        for attr in parts[i:]:
            if not hasattr(obj, attr):
                return False
            obj = getattr(obj, attr)
        return True
    return False


# A name followed by ``/1`` is a file format's identifier (``bidemosyn.demo/1``), not a Python path.
# The changelog names old paths on purpose.
DOC_NAMES = sorted({(p.name, m.group(0)) for p in PAGES if p.name != "CHANGELOG.md"
                    for m in DOTTED.finditer(p.read_text())
                    if not re.match(r"/\d", p.read_text()[m.end():m.end() + 2])})


@pytest.mark.parametrize("page,name", DOC_NAMES)
def test_every_dotted_name_in_the_docs_resolves(page, name):
    assert _resolves(name), f"{page} names {name}, which does not resolve"
