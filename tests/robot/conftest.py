"""Shared fixtures: small arms with hand-computable motion."""

import pytest

from jointlang_kernel.robot.models import parse_arm
from jointlang_kernel.session import Session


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


class Sink:
    """What a session wrote, displayed and warned, for assertions."""

    def __init__(self):
        self.out, self.figures, self.warnings = [], [], []


@pytest.fixture
def sink():
    return Sink()


@pytest.fixture
def session(tmp_path, sink):
    """A two-link session that records everything it writes in ``sink``."""
    return Session("two_link_planar", write=sink.out.append, display=sink.figures.append,
                   workdir=tmp_path, warn=sink.warnings.append)
