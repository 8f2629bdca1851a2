import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "kernel"))
os.environ.setdefault("JOINTLANG_SPEED", "max")


@pytest.fixture
def kernel():
    """The in-process kernel with a fresh session."""
    from kernel_harness import fresh_kernel

    return fresh_kernel()
