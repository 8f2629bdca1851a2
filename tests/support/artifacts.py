"""Where the suites keep what they measure and the screenshots they take: ``$JOINTLANG_ARTIFACTS``
(CI sets it to the checkout's ``artifacts/``), else a folder in the system's temporary directory,
so that a test run writes nothing into the checkout. ``benchmarks/reliability_table.py`` reads
the reliability figures from the same place."""

from __future__ import annotations

import os
import tempfile
from pathlib import Path

ENV_VAR = "JOINTLANG_ARTIFACTS"


def artifacts(*parts: str) -> Path:
    """The folder ``parts`` under the artifacts folder, made if missing."""
    folder = Path(os.environ.get(ENV_VAR) or Path(tempfile.gettempdir()) / "jointlang-artifacts", *parts)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def reliability_file() -> Path:
    """The JSON-lines file of the robustness suites' figures."""
    return artifacts() / "reliability.jsonl"
