"""Shared fixtures: small arms with hand-computable motion."""

import pytest

from jointlang_kernel.robot.models import parse_arm


def one_joint_arm(lo=-1000.0, hi=1000.0, max_accel=180.0, dt=0.1, home=0.0):
    """A single revolute joint: easy to compute by hand."""
    return parse_arm(
        f"""
name = "one"
length_unit = "cm"
dt = {dt}
[[joints]]
theta = 0.0
d = 0.0
a = 10.0
alpha = 0.0
range = [{lo}, {hi}]
max_accel = {max_accel}
home = {home}
""",
        filename="one.toml",
    )


@pytest.fixture
def make_arm():
    """The one-joint arm factory: make_arm(lo=..., hi=..., max_accel=...)."""
    return one_joint_arm
