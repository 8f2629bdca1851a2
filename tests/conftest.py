"""Fixtures shared by the suites (their helper modules are in tests/support/)."""

import pytest


@pytest.fixture
def kernel():
    """The in-process kernel with a fresh session."""
    from kernel_harness import fresh_kernel

    return fresh_kernel()
