"""The docs tell the truth: the reference's tables are the declarations, every measured table names a
benchmark script that exists, and the architecture page names the modules there are."""

from __future__ import annotations

import importlib.util
import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs"


def _load(path: Path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_the_built_in_and_magic_tables_are_the_declarations_themselves():
    """docs/language.md's tables are written by scripts/doc_tables.py from the one declaration of each
    built-in and magic: run it after adding or changing one."""
    tables = _load(ROOT / "scripts" / "doc_tables.py")
    text = (DOCS / "language.md").read_text(encoding="utf-8")
    assert tables.rewrite(text, "language") == text, "docs/language.md tables are stale: run python scripts/doc_tables.py"


def test_the_architecture_module_map_is_the_modules_own_docstrings():
    """Every module of the package is on the map, with what its docstring says it is for."""
    tables = _load(ROOT / "scripts" / "doc_tables.py")
    text = (DOCS / "architecture.md").read_text(encoding="utf-8")
    assert tables.rewrite(text, "architecture") == text, "docs/architecture.md's module map is stale: run python scripts/doc_tables.py"


def test_every_measured_table_names_a_benchmark_script_that_exists():
    record = _load(ROOT / "benchmarks" / "record.py")
    found = 0
    for page in DOCS.glob("*.md"):
        text = page.read_text(encoding="utf-8")
        assert text.count("<!-- measured: ") == text.count("<!-- end of measured -->"), page.name
        for command in record.commands(text):
            argv = record._argv(command)
            script = ROOT / argv[1]
            assert script.is_file() and script.parts[-3:-1][0] in ("benchmarks",) or "benchmarks" in script.parts, \
                (page.name, command)
            found += 1
    assert found >= 6


def test_measured_blocks_are_rewritten_from_what_their_command_prints(monkeypatch):
    record = _load(ROOT / "benchmarks" / "record.py")
    page = "a\n<!-- measured: python benchmarks/x.py -->\nold table\n<!-- end of measured -->\nb\n"
    monkeypatch.setattr(record, "measure", lambda command: f"printed by {command}\n")
    assert record.rewrite(page) == "a\n<!-- measured: python benchmarks/x.py -->\nprinted by python benchmarks/x.py\n<!-- end of measured -->\nb\n"
    assert record.rewrite(page, only="nothing") == page


def test_the_architecture_page_names_no_module_that_does_not_exist():
    text = (DOCS / "architecture.md").read_text(encoding="utf-8")
    package = ROOT / "jointlang_kernel"
    modules = {p.relative_to(package).as_posix() for p in package.rglob("*.py")}
    named = set(re.findall(r"(?<![\w/])((?:lang|robot|viewer|kernel)/[a-z_]+\.py)\b", text))
    stale = sorted(named - modules)
    assert not stale, f"docs/architecture.md names modules that do not exist: {stale}"
