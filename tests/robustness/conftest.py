"""Set-up of the robustness suites: their helper modules are importable and the bounded
hypothesis profile "ci" (robust_support.py) is registered."""

from __future__ import annotations

import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

import robust_support  # noqa: E402,F401  (registers the "ci" profile)
