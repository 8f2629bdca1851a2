"""The README's "Reliability" table from the figures the robustness suites recorded.

The suites in tests/robustness/ append one JSON line per figure to ``reliability.jsonl`` in the
artifacts folder, ``$JOINTLANG_ARTIFACTS`` or a temporary one (tests/support/artifacts.py; CI sets
it to ``artifacts/``), as ``{"suite", "figure", "value", "unit", "recorded"}``; the newest value of every
(suite, figure) goes into the table, suites in the order they first appear.

    python -m pytest tests/robustness -q --all    # records the figures
    python benchmarks/reliability_table.py        # prints the markdown table
    python benchmarks/reliability_table.py FILE   # another results file
"""

from __future__ import annotations

import importlib.util
import json
import sys
from pathlib import Path


def default_file() -> Path:
    """Where the suites wrote their figures (the tests' own definition of the place)."""
    spec = importlib.util.spec_from_file_location(
        "jointlang_test_artifacts", Path(__file__).resolve().parents[1] / "tests" / "support" / "artifacts.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module.reliability_file()


def load(path: Path) -> dict[tuple[str, str], dict]:
    """The newest record of every (suite, figure), in first-seen order."""
    latest: dict[tuple[str, str], dict] = {}
    for n, line in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
        if not line.strip():
            continue
        try:
            rec = json.loads(line)
            key = (rec["suite"], rec["figure"])
        except (ValueError, KeyError, TypeError):
            print(f"{path}:{n}: skipped a line that is not a figure record", file=sys.stderr)
            continue
        if key in latest and rec.get("recorded", "") < latest[key].get("recorded", ""):
            continue
        latest[key] = rec
    order = {}
    for suite, _ in latest:
        order.setdefault(suite, len(order))
    return dict(sorted(latest.items(), key=lambda kv: order[kv[0][0]]))


def _value(rec: dict) -> str:
    v = rec["value"]
    if isinstance(v, float):
        text = f"{v:,.1f}" if abs(v) >= 10 else f"{v:.3g}"
    elif isinstance(v, int):
        text = f"{v:,}"
    else:
        text = str(v)
    return f"{text} {rec.get('unit', '')}".strip()


def table(records: dict[tuple[str, str], dict]) -> str:
    lines = ["| Suite | Figure | Value |", "|---|---|---:|"]
    previous = None
    for (suite, figure), rec in records.items():
        lines.append(f"| {suite if suite != previous else ''} | {figure} | {_value(rec)} |")
        previous = suite
    return "\n".join(lines)


def main(argv: list[str]) -> int:
    path = Path(argv[0]) if argv else default_file()
    if not path.is_file():
        print(f"{path} does not exist: run `python -m pytest tests/robustness --all` first", file=sys.stderr)
        return 1
    records = load(path)
    if not records:
        print(f"{path} has no figures", file=sys.stderr)
        return 1
    print("## Reliability\n")
    print(table(records))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
