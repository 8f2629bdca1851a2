import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(Path(__file__).resolve().parent))


@pytest.fixture
def kernel():
    """The in-process kernel with a fresh session."""
    from kernel_harness import fresh_kernel

    return fresh_kernel()
