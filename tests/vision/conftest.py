import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "kernel"))


@pytest.fixture
def kernel():
    """The in-process kernel with a fresh session."""
    from kernel_harness import fresh_kernel

    return fresh_kernel()


@pytest.fixture
def session(tmp_path):
    """A session on the pick-and-place arm; what the program printed is in ``session.out``."""
    from jointlang_kernel.session import Session

    out = []
    s = Session("scara_gripper", write=out.append, workdir=tmp_path, warn=lambda text: None)
    s.out = out
    return s
