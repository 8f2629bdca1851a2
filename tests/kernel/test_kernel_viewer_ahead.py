"""A kernel imports the 3D view's libraries between requests once its session is built, so a %view
costs only its own work; until the session is built it asks again later, and it gives up in the end."""

from __future__ import annotations

import json
import subprocess
import sys

SCRIPT = r"""
import json, sys, types
from jointlang_kernel.kernel.kernel import JointLangKernel

later = []
kernel = types.SimpleNamespace(io_loop=types.SimpleNamespace(call_later=lambda *a: later.append(a)),
                               cells=types.SimpleNamespace(session_if_built=lambda: None), log=None)
kernel._import_the_viewer = lambda tries=30: JointLangKernel._import_the_viewer(kernel, tries)
JointLangKernel._import_the_viewer(kernel)            # the session is still being built: later
JointLangKernel._import_the_viewer(kernel, tries=1)   # the last try: no more asking
before = "ipywidgets" in sys.modules or "meshcat" in sys.modules
kernel.cells = types.SimpleNamespace(session_if_built=lambda: object())
JointLangKernel._import_the_viewer(kernel)
json.dump({"asked_again": len(later), "before": before,
           "after": all(m in sys.modules for m in ("ipywidgets", "anywidget", "meshcat",
                                                    "jointlang_kernel.viewer.panel"))}, sys.stdout)
"""


def test_the_viewer_is_imported_once_the_session_is_built_and_not_before():
    done = subprocess.run([sys.executable, "-c", SCRIPT], capture_output=True, text=True, timeout=120)
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == {"asked_again": 1, "before": False, "after": True}
