"""Fixtures of the vision tests."""

import pytest


@pytest.fixture
def session(tmp_path):
    """A session on the pick-and-place arm; what the program printed is in ``session.out``."""
    from jointlang_kernel.session import Session

    out = []
    s = Session("scara_gripper", write=out.append, workdir=tmp_path, warn=lambda text: None)
    s.out = out
    return s
