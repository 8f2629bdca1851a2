"""notebooks/07_jointlang_in_python.ipynb run on the python3 kernel with nbclient, as a new user
would run it (``pytest --nbval`` compares its stored outputs separately)."""

import re
from pathlib import Path

import pytest
from course_build import build
from kernels import ANSI

pytestmark = [pytest.mark.slow, pytest.mark.notebooks]

REPO = Path(__file__).resolve().parents[2]
NOTEBOOK = REPO / "notebooks" / "07_jointlang_in_python.ipynb"


def _text(cell) -> str:
    return "".join(out.get("text", "") + out.get("data", {}).get("text/plain", "") for out in cell.outputs)


def test_the_notebook_runs_on_the_python_kernel_and_fails_only_where_it_says(tmp_path):
    nb = build.executed(NOTEBOOK, tmp_path / NOTEBOOK.name, allow_errors=True)   # what it writes stays in tmp_path
    assert nb.metadata["kernelspec"]["name"] == "python3"
    assert nb.metadata["language_info"]["name"] == "python"
    problems = []
    for index, cell in enumerate(nb.cells):
        if cell.cell_type != "code":
            continue
        errors = [out for out in cell.outputs if out.output_type == "error"]
        intended = "raises-exception" in cell.metadata.get("tags", [])
        if bool(errors) != intended:
            problems.append(f"cell {index} ({'no error' if intended else 'an error'}):\n{cell.source}\n{errors}")
        for err in errors:
            text = ANSI.sub("", "\n".join(err.traceback))
            if "Traceback" in text or not re.match(r"In\[\d+\]:\d+:\d+: error: ", text):
                problems.append(f"cell {index} shows a Python traceback, not a JointLang error:\n{text}")
    assert not problems, "\n\n".join(problems)
    shown = "\n".join(_text(cell) for cell in nb.cells if cell.cell_type == "code")
    for expected in ["joint 1 moved to 60.0 degrees",              # a %jointlang statement
                     "<JointLang run of 'two_link_planar': 21 samples, 2 s, ended: stopped>",   # --out run
                     "[[  0. -90.  45.]]",                         # get_variable: a numpy array
                     "target: 45 and -30 degrees",                 # set_variable, read by JointLang
                     "<Figure 700x400: Joint 1 (shoulder) of two_link_planar>",                  # %plot
                     "wrote python_run.m"]:
        assert expected in shown
    assert (tmp_path / "python_run.m").read_text().count("\npos = [") == 1
