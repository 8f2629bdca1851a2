"""pytest set-up for `pytest --nbval notebooks/`. The kernels nbval starts run the arm
headless at full speed (JOINTLANG_SPEED=max, set by the repository's conftest.py), as
notebooks/build.py did when it stored the outputs.

nbval checks the tours and the solutions against their stored outputs, and the student
versions (stored without outputs, every cell tagged nbval-ignore-output) for their structure.
The nbgrader sources under source/ carry no outputs: the solutions are their executed copies,
so nbval does not run them twice.
"""

collect_ignore = ["source", "release", "submitted", "autograded", "feedback"]


def pytest_collection_modifyitems(items):
    """A %view's stored view (its recorded run) is replaced at the end of every later run by a
    display update, which nbval does not apply to the earlier cell: compare its caption (through
    the sanitize patterns) and not the recorded run itself, as nbval already does for pictures."""
    from jointlang_kernel.viewer.publish import REPLAY_MIME

    for notebook in {item.parent for item in items}:
        skip = getattr(notebook, "skip_compare", None)
        if skip is not None and REPLAY_MIME not in skip:
            notebook.skip_compare = skip + (REPLAY_MIME,)
