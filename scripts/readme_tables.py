"""Write the README's tables of built-ins and magics from the declarations themselves.

    python scripts/readme_tables.py           # rewrite the tables in README.md
    python scripts/readme_tables.py --check   # exit 1 if README.md differs (tests/test_readme.py)

A built-in is declared once (its signature and doc in lang/builtins.py or robot/builtins.py) and a
magic once (kernel/magics.py): the README shows what %help shows, so it cannot drift.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[1] / "README.md"


def _cell(text: str) -> str:
    return text.rstrip(".").replace("|", "\\|")


def _table(head: str, rows: list[tuple[str, str]]) -> str:
    lines = [f"| {head} | what it does |", "|---|---|"]
    lines += [f"| `{_cell(name)}` | {_cell(doc)} |" for name, doc in rows]
    return "\n".join(lines)


def tables() -> dict[str, str]:
    """Each generated table by its marker name."""
    from jointlang_kernel.kernel.magics import MAGICS
    from jointlang_kernel.lang.builtins import CONSTANTS, STANDARD_BUILTINS
    from jointlang_kernel.session import Session

    everything = Session().interpreter.builtins
    language = [(b.signature, b.doc) for b in STANDARD_BUILTINS.values()]
    language += [(c.name, c.doc) for c in CONSTANTS.values()]
    robot = [(b.signature, b.doc) for name, b in everything.items() if name not in STANDARD_BUILTINS]
    magics = [(m.usage, m.doc) for m in MAGICS.values()]
    return {"language built-ins": _table("built-in", language),
            "robot built-ins": _table("built-in", robot),
            "magics": _table("magic", magics)}


def rewrite(text: str) -> str:
    for name, table in tables().items():
        pattern = re.compile(rf"(<!-- table: {re.escape(name)} -->\n).*?(\n<!-- end of table -->)", re.S)
        if not pattern.search(text):
            raise SystemExit(f"README.md has no '<!-- table: {name} -->' marker")
        text = pattern.sub(lambda m: m.group(1) + table + m.group(2), text)
    return text


def main(argv: list[str]) -> int:
    old = README.read_text(encoding="utf-8")
    new = rewrite(old)
    if "--check" in argv:
        return 0 if new == old else 1
    README.write_text(new, encoding="utf-8")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
