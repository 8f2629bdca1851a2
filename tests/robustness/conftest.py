"""Set-up of the robustness suites: their helper modules are importable, runs are unpaced,
and the bounded hypothesis profile "ci" (robust_support.py) is registered."""

from __future__ import annotations

import os
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
os.environ.setdefault("JOINTLANG_SPEED", "max")

import robust_support  # noqa: E402,F401  (registers the "ci" profile)
