"""nbgrader itself grades the see-locate-pick-place assignment: the solution earns every point,
the untouched student release none."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
NAME = "07_see_locate_pick_place"

pytestmark = [pytest.mark.slow, pytest.mark.nbgrader]


def test_nbgrader_gives_the_solution_full_marks_and_the_release_none(tmp_path):
    from nbgrader.api import Gradebook

    course = tmp_path / "course"
    shutil.copytree(REPO / "notebooks" / "source" / NAME, course / "source" / NAME)
    config = (REPO / "notebooks" / "nbgrader_config.py").read_text()
    (course / "nbgrader_config.py").write_text(config)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    nbgrader = [sys.executable, "-m", "nbgrader"]
    subprocess.run(nbgrader + ["generate_assignment", NAME, "--force"], cwd=course, env=env, check=True,
                   capture_output=True, timeout=300)
    for student, notebook in (("solver", REPO / "notebooks" / "solutions" / f"{NAME}.ipynb"),
                              ("starter", course / "release" / NAME / f"{NAME}.ipynb")):
        folder = course / "submitted" / student / NAME
        folder.mkdir(parents=True)
        shutil.copy(notebook, folder / f"{NAME}.ipynb")
    subprocess.run(nbgrader + ["autograde", NAME, "--force"], cwd=course, env=env, check=True,
                   capture_output=True, timeout=600)
    with Gradebook(f"sqlite:///{course / 'gradebook.db'}") as gradebook:
        solved = gradebook.find_submission(NAME, "solver")
        started = gradebook.find_submission(NAME, "starter")
        assert (solved.score, solved.max_score) == (9.0, 9.0)
        assert started.score == 0.0
