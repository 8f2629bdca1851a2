"""Write the docs' generated tables from the declarations themselves.

    python scripts/doc_tables.py           # rewrite the tables in docs/language.md and docs/architecture.md
    python scripts/doc_tables.py --check   # exit 1 if a page differs (tests/test_docs.py)

A built-in is declared once (its signature and doc in lang/builtins.py or robot/builtins.py) and a
magic once (kernel/magics.py): the language reference shows what %help shows. The architecture page's
module map is each module's own docstring (its first paragraph). Neither can drift.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
PAGES = {"language": ROOT / "docs" / "language.md", "architecture": ROOT / "docs" / "architecture.md"}


def _cell(text: str) -> str:
    return text.rstrip(".").replace("|", "\\|")


def _table(head: str, rows: list[tuple[str, str]]) -> str:
    lines = [f"| {head} | what it does |", "|---|---|"]
    lines += [f"| `{_cell(name)}` | {_cell(doc)} |" for name, doc in rows]
    return "\n".join(lines)


def _module_summary(path: Path) -> str:
    import ast

    doc = ast.get_docstring(ast.parse(path.read_text(encoding="utf-8"))) or ""
    return " ".join(doc.split("\n\n")[0].split())


def module_map() -> str:
    """Every module of the package with the first paragraph of its docstring, floor by floor."""
    package = ROOT / "jointlang_kernel"
    paths = sorted(p for p in package.rglob("*.py")
                   if p.name not in ("__main__.py", "_version.py") and "templates" not in p.parts)   # _version.py: written by the build
    rows = [(p.relative_to(package).as_posix(), _module_summary(p)) for p in paths]
    lines = ["| module | what it is for |", "|---|---|"]
    lines += [f"| `{_cell(name)}` | {_cell(doc)} |" for name, doc in rows]
    return "\n".join(lines)


def tables() -> dict[str, dict[str, str]]:
    """Each page's generated tables by their marker names."""
    from jointlang_kernel.kernel.magics import MAGICS
    from jointlang_kernel.lang.builtins import CONSTANTS, STANDARD_BUILTINS
    from jointlang_kernel.session import Session

    everything = Session().interpreter.builtins
    language = [(b.signature, b.doc) for b in STANDARD_BUILTINS.values()]
    language += [(c.name, c.doc) for c in CONSTANTS.values()]
    robot = [(b.signature, b.doc) for name, b in everything.items() if name not in STANDARD_BUILTINS]
    magics = [(m.usage, m.doc) for m in MAGICS.values()]
    return {"language": {"language built-ins": _table("built-in", language),
                         "robot built-ins": _table("built-in", robot),
                         "magics": _table("magic", magics)},
            "architecture": {"modules": module_map()}}


def rewrite(text: str, page: str = "language") -> str:
    for name, table in tables()[page].items():
        pattern = re.compile(rf"(<!-- table: {re.escape(name)} -->\n).*?(\n<!-- end of table -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"docs/{page}.md has no '<!-- table: {name} -->' marker")
        text = pattern.sub(lambda m: m.group(1) + table + m.group(2), text)
    return text


def main(argv: list[str]) -> int:
    stale = 0
    for page, path in PAGES.items():
        old = path.read_text(encoding="utf-8")
        new = rewrite(old, page)
        stale += new != old
        if "--check" not in argv:
            path.write_text(new, encoding="utf-8")
    return 1 if stale and "--check" in argv else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
