"""pytest set-up for the whole repository.

Every kernel, notebook and session a test starts runs the arm headless at full speed:
a live view would otherwise pace each run at real time. (A test that needs pacing sets
JOINTLANG_SPEED itself for the kernel it starts.)

Two tiers. ``python -m pytest`` runs the fast tier: every test not marked ``slow``, with a
sample of each long parameter list (tests/support/tiers.py). ``python -m pytest --all`` runs
everything, the slow suites too (browser, hub, nbgrader, the notebooks under nbval, soak,
fuzz, the gcc/Octave differential suites, kernel faults, benchmarks, every corruption): what
CI runs. A ``-m`` expression chooses by itself, and a test file named on the command line
runs whole.  Hypothesis keeps its example database in a temporary folder, and the suites'
figures and screenshots go to the artifacts folder (tests/support/artifacts.py): a test run
writes nothing into the checkout.
"""

import os
import shutil
import sys
import tempfile
from pathlib import Path

import pytest

os.environ["JOINTLANG_SPEED"] = "max"
sys.path.insert(0, str(Path(__file__).parent / "tests" / "support"))   # helpers shared by the suites


def pytest_addoption(parser):
    parser.addoption("--all", action="store_true", default=False, dest="run_all",
                     help="run every test, the slow suites too (what CI runs); without it only the fast tier runs")


def pytest_configure(config):
    from hypothesis.configuration import set_hypothesis_home_dir

    config._jointlang_hypothesis = tempfile.mkdtemp(prefix="jointlang-hypothesis-")
    set_hypothesis_home_dir(config._jointlang_hypothesis)


def pytest_unconfigure(config):
    folder = getattr(config, "_jointlang_hypothesis", None)
    if folder:
        shutil.rmtree(folder, ignore_errors=True)


def pytest_report_header(config):
    if _fast_tier(config):
        return "fast tier: tests marked slow are left out (python -m pytest --all runs everything)"
    return None


def _fast_tier(config) -> bool:
    return not config.getoption("run_all") and not config.getoption("markexpr")


def _named_files(config) -> set[Path]:
    """The test files named on the command line (a path or a node id, not a folder)."""
    named = set()
    for arg in config.args:
        path = Path(config.invocation_params.dir, arg.split("::")[0]).resolve()
        if path.is_file():
            named.add(path)
    return named


def pytest_itemcollected(item):
    if type(item).__module__.startswith("nbval"):   # each notebook runs in a kernel of its own
        item.add_marker(pytest.mark.slow)
        item.add_marker(pytest.mark.nbval)


@pytest.hookimpl(trylast=True)
def pytest_collection_modifyitems(config, items):
    if not _fast_tier(config):
        return
    named = _named_files(config)
    slow = [item for item in items if item.get_closest_marker("slow") and Path(item.path).resolve() not in named]
    if slow:
        left_out = set(map(id, slow))
        config.hook.pytest_deselected(items=slow)
        items[:] = [item for item in items if id(item) not in left_out]
