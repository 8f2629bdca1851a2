"""Who the student is, for assignments whose numbers differ from student to student.

While a student works on a hub, JupyterHub tells the kernel (``JUPYTERHUB_USER``). While nbgrader
autogrades, it starts each submission's kernel in ``autograded/<student id>/<assignment>/``, so the
folder names the student. The two agree where the hub's user names are nbgrader's student ids (the
usual nbgrader-on-JupyterHub set-up). Without either (a laptop, the course's own build) there is
no student and every number is the assignment's default.
"""

from __future__ import annotations

import os
import zlib
from pathlib import Path

SEED_RANGE = 1_000_000


def student_id(cwd: str | Path | None = None, env=None) -> str:
    """nbgrader's student id when the kernel grades a submission, else the hub's user name, else ''."""
    env = os.environ if env is None else env
    here = Path.cwd() if cwd is None else Path(cwd)
    if len(here.parts) >= 3 and here.parent.parent.name == "autograded":
        return here.parent.name
    return env.get("JUPYTERHUB_USER", "")


def student_seed(ident: str) -> int:
    """A whole number from 0 to SEED_RANGE - 1 fixed by the student id (0 without one)."""
    return zlib.crc32(ident.encode("utf-8")) % SEED_RANGE if ident else 0
