"""The programs some suites check JointLang against or drive it with (Chromium, GNU Octave, gnuplot,
gcc, configurable-http-proxy, JupyterHub): where one is missing its tests are skipped, except in CI
(``CI=true``), where ``.ci/run`` installs every one and a missing one is a failure."""

from __future__ import annotations

import os
import shutil

import pytest

IN_CI = os.environ.get("CI", "").strip().lower() == "true"


def needed(tool: str, found: str | bool | None = None) -> str:
    """The path of ``tool`` (or ``found``, where the caller looked it up another way); skips the test
    when there is none, or fails it under CI."""
    path = found if found is not None else shutil.which(tool)
    if path:
        return path
    if IN_CI:
        pytest.fail(f"{tool} is not installed: the test must run in CI (.ci/run installs it)")
    pytest.skip(f"{tool} is not installed (the test runs in CI)")
