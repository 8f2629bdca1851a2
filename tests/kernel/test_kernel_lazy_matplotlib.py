"""A kernel imports matplotlib only when it draws: its start, ``%arm`` and a run leave it out (its
import, and a first user's font list, cost a second), and the first ``Plot()`` brings it in. Read
from outside the kernel, in the files its process has mapped (matplotlib's extension modules, once
imported)."""

from __future__ import annotations

import atexit
import shutil
import tempfile
from pathlib import Path

import kernels
import psutil
import pytest

REPO = Path(__file__).resolve().parents[2]
IPYTHON_DIR = tempfile.mkdtemp(prefix="jointlang-test-ipython-")
atexit.register(shutil.rmtree, IPYTHON_DIR, ignore_errors=True)
RUN = "matrix c = [0; 20; -20/3];\nPushJointPoly(1, c, 3);\nStartTimer();\nWait(3);"


def _matplotlib_mapped(pid: int) -> bool:
    return any("/matplotlib/" in m.path for m in psutil.Process(pid).memory_maps())


@pytest.mark.timeout(180)
def test_a_kernel_imports_matplotlib_only_for_its_first_plot(tmp_path):
    km, kc = kernels.start("jointlang", tmp_path, IPYTHON_DIR)
    try:
        pid = km.provisioner.pid
        for cell in ("int x = 1;", "%arm two_link_planar", RUN, 'printf("%d", x);'):
            kernels.ok(kc, cell)
        assert not _matplotlib_mapped(pid)
        kernels.ok(kc, "Plot();")
        assert _matplotlib_mapped(pid)
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
