"""Fixtures of the viewer tests."""

from __future__ import annotations

import pytest

from jointlang_kernel.robot.robot import Robot


@pytest.fixture
def robot() -> Robot:
    """The paper's two-link planar arm at home, with no observers."""
    return Robot("two_link_planar")
