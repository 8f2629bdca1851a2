"""The figures the robustness suites print, kept as JSON lines in the artifacts folder's
``reliability.jsonl`` (see tests/support/artifacts.py).

Each call of :func:`record` appends one line ``{"suite", "figure", "value", "unit", "recorded"}``
and prints it; ``benchmarks/reliability_table.py`` turns the newest value of every
(suite, figure) into the README's "Reliability" table.
"""

from __future__ import annotations

import datetime
import json

from artifacts import reliability_file


def record(suite: str, figure: str, value, unit: str = "") -> None:
    """Append one figure of a suite to the results file (and show it in the test log)."""
    if isinstance(value, float):
        value = round(value, 3)
    line = {"suite": suite, "figure": figure, "value": value, "unit": unit,
            "recorded": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds")}
    with reliability_file().open("a", encoding="utf-8") as fh:
        fh.write(json.dumps(line) + "\n")
    print(f"[reliability] {suite}: {figure} = {value} {unit}".rstrip())
