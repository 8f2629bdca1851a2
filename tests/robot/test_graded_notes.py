"""The session's notes and warnings in a graded notebook: the real kernel run by nbclient, then
nbgrader's own IgnorePattern preprocessor and grade rule (a graded cell with any stderr scores 0).

Every line the session writes to stderr starts with "warning: ", so the course's
``c.IgnorePattern.pattern = r"^warning: "`` lets a correct cell with a note keep its points.
"""

import os
from pathlib import Path

import nbformat
from nbclient import NotebookClient
from nbgrader.preprocessors import IgnorePattern
from nbgrader.utils import determine_grade

REPO = Path(__file__).resolve().parents[2]

HELD_BACK_RUN = """PushJointPoly(1, [0, 240, -160], 1.5);
PushJointPoly(2, [-10], 0.1);
StartTimer();"""
CHECK = 'assert(abs(GetJointAngle(1) - 90) < 1.5, "joint 1 ends near 90 degrees");'



def _graded(source: str, grade_id: str):
    return nbformat.v4.new_code_cell(source, metadata={"nbgrader": {
        "grade": True, "solution": False, "locked": True, "points": 1, "grade_id": grade_id, "schema_version": 3}})


def _run(tmp_path, cells):
    nb = nbformat.v4.new_notebook(cells=cells, metadata={
        "kernelspec": {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}})
    env = dict(os.environ, PYTHONPATH=os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p))
    client = NotebookClient(nb, timeout=60, kernel_name="jointlang", allow_errors=True,
                            resources={"metadata": {"path": str(tmp_path)}})
    client.km = client.create_kernel_manager()
    client.start_new_kernel(env=env, cwd=str(tmp_path))   # the kernel imports this checkout
    client.start_new_kernel_client()
    try:
        for index, cell in enumerate(nb.cells):
            client.execute_cell(cell, index)
    finally:
        client._cleanup_kernel()
    return nb


def _stderr(cell) -> str:
    return "".join(o.text for o in cell.outputs if o.output_type == "stream" and o.name == "stderr")


def test_notes_and_warnings_pass_a_graded_cell_with_the_course_ignore_pattern(tmp_path):
    nb = _run(tmp_path, [
        _graded(HELD_BACK_RUN, "run"),
        _graded(CHECK, "check"),
        _graded("PushJointPoly(1, [10], 1);", "unstarted"),
        _graded("int later = 1;", "later"),
        _graded('int broken = 1 / 0;', "broken"),
    ])
    run, check, unstarted, later, broken = nb.cells
    notes = _stderr(run).splitlines()
    assert [line.split(": ", 1)[0] for line in notes] == ["warning"] * len(notes) and len(notes) == 2
    assert any("In[1]:2:1: the polynomial for joint 2 lasts 0.1 s" in line for line in notes)
    assert any("joint 1 (shoulder) was held back by its 180°/s² limit" in line for line in notes)
    assert _stderr(unstarted).startswith("warning: polynomials were pushed but StartTimer() was never called")
    assert _stderr(check) == _stderr(later) == "" and broken.outputs[-1].output_type == "error"
    # without the pattern nbgrader zeroes the cells with notes; with it only the real error costs points
    assert [determine_grade(c)[0] for c in nb.cells] == [0, 1, 0, 1, 0]
    ignore = IgnorePattern(pattern=r"^warning: ", enabled=True)
    for index, cell in enumerate(nb.cells):
        ignore.preprocess_cell(cell, {}, index)
    assert [determine_grade(c)[0] for c in nb.cells] == [1, 1, 1, 1, 0]
