"""The ``jointlang`` command as a student runs it: a process of this interpreter, importing this
checkout's package, with its stdout and stderr as text."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def jointlang(*args: str, cwd: Path | str, timeout: float = 120) -> subprocess.CompletedProcess:
    """``jointlang ARGS...`` run in ``cwd``."""
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p))
    return subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", *args], cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=timeout)
