"""The course folder as an instructor keeps it: copied out of the repository, and kept in git."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import nbformat

REPO = Path(__file__).resolve().parents[2]
NOTEBOOKS = REPO / "notebooks"


def test_build_py_builds_a_course_copied_out_of_the_repository(tmp_path):
    course = tmp_path / "my-course"
    (course / "source").mkdir(parents=True)
    for name in ("build.py", "nbgrader_config.py", ".gitignore"):
        shutil.copy(NOTEBOOKS / name, course / name)
    shutil.copytree(NOTEBOOKS / "source" / "03_simple_trajectory", course / "source" / "03_simple_trajectory")
    (course / "solutions").mkdir()
    (course / "assignments").mkdir()
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    done = subprocess.run([sys.executable, "build.py"], cwd=course, env=env, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr[-2000:]
    assert "2 notebook(s)" in done.stdout
    solution = nbformat.read(course / "solutions" / "03_simple_trajectory.ipynb", as_version=4)
    assert any("✓ the program's run" in "".join(o.get("text", "") for o in c.get("outputs", []))
               for c in solution.cells)
    assert not (tmp_path / "docs").exists(), "nothing is written outside the course"


def test_a_course_kept_in_git_keeps_an_assignments_arm_and_scene_files(tmp_path):
    course = tmp_path / "course"
    course.mkdir()
    shutil.copy(NOTEBOOKS / ".gitignore", course / ".gitignore")
    subprocess.run(["git", "init", "-q"], cwd=course, check=True)
    kept = ["source/08_my_arm/my_arm.toml", "source/08_my_arm/scene.toml", "source/08_my_arm/target.png",
            "source/08_my_arm/notes.html", "source/08_my_arm/helper.m"]
    dropped = ["solutions/assignment1.m", "solutions/arm.toml", "replay.html", "figure.png", "gradebook.db",
               "autograded/ada/x.ipynb"]
    for path in kept + dropped:
        (course / path).parent.mkdir(parents=True, exist_ok=True)
        (course / path).write_text("x")
    ignored = subprocess.run(["git", "check-ignore", *kept, *dropped], cwd=course, capture_output=True,
                             text=True).stdout.split()
    assert sorted(ignored) == sorted(dropped)
