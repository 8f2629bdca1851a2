"""The two tiers of the suite (conftest.py): a plain run leaves the tests marked slow out, ``--all``
and a ``-m`` expression choose for themselves, a file named on the command line runs whole, and a
sampled parameter list keeps every N-th case in the fast tier. Checked on a small project of its
own that has this repository's conftest.py and tiers helper."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

TESTS = '''
import pytest
from tiers import sampled


def test_quick():
    pass


@pytest.mark.slow
def test_long():
    pass


@pytest.mark.parametrize("n", sampled([pytest.param(n, id=str(n)) for n in range(7)], 3, pytest.mark.corruptions))
def test_case(n):
    pass
'''


@pytest.fixture(scope="module")
def project(tmp_path_factory) -> Path:
    folder = tmp_path_factory.mktemp("tiers")
    shutil.copy(ROOT / "conftest.py", folder / "conftest.py")
    (folder / "tests" / "support").mkdir(parents=True)
    shutil.copy(ROOT / "tests" / "support" / "tiers.py", folder / "tests" / "support" / "tiers.py")
    (folder / "pytest.ini").write_text("[pytest]\naddopts = -p no:cacheprovider --strict-markers\n"
                                       "markers =\n    slow: s\n    corruptions: c\n")
    (folder / "test_a.py").write_text(TESTS)
    (folder / "test_b.py").write_text("import pytest\n\n\n@pytest.mark.slow\ndef test_other():\n    pass\n")
    return folder


def collected(project: Path, *args: str) -> list[str]:
    env = dict(os.environ, PYTEST_DISABLE_PLUGIN_AUTOLOAD="1")   # the project needs no plugin: a quick start
    proc = subprocess.run([sys.executable, "-m", "pytest", "--collect-only", "-q", *args], cwd=project, env=env,
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    return sorted(line for line in proc.stdout.splitlines() if "::" in line)


def test_the_tiers_choose_the_tests(project):
    fast = ["test_a.py::test_case[0]", "test_a.py::test_case[3]", "test_a.py::test_case[6]", "test_a.py::test_quick"]
    every = sorted(fast + ["test_a.py::test_long", "test_b.py::test_other"]
                   + [f"test_a.py::test_case[{n}]" for n in (1, 2, 4, 5)])
    assert collected(project) == fast
    assert collected(project, "--all") == every
    assert collected(project, "-m", "slow or not slow") == every
    assert collected(project, "-m", "corruptions") == [f"test_a.py::test_case[{n}]" for n in (1, 2, 4, 5)]
    assert collected(project, "test_b.py") == ["test_b.py::test_other"]          # named: runs whole
    assert collected(project, ".") == fast                                           # a folder: the fast tier
