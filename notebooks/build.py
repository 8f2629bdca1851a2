"""Build the course notebooks from their nbgrader sources, and redraw the README's joint plot.

    python notebooks/build.py                        # every notebook, then docs/images/plots.png
    python notebooks/build.py 03_simple_trajectory   # one assignment (or a tour notebook's path)

``notebooks/source/<assignment>/<assignment>.ipynb`` is the only copy an instructor edits. From it:

* ``notebooks/solutions/<assignment>.ipynb`` is the source without its hidden tests, executed: the
  solution regions filled in, every visible check passing, its stored outputs the ones
  ``pytest --nbval`` compares against. It can be given to students after the deadline: the hidden
  tests (only in ``source/``, and run by ``nbgrader autograde``) are in neither its code nor its outputs.
* ``notebooks/assignments/<assignment>.ipynb`` is nbgrader's student release
  (``nbgrader generate_assignment``: solutions replaced by the stub, hidden tests removed, no
  outputs). It ships without outputs, so nbval has nothing of the unfinished skeleton to compare:
  each code cell is tagged ``nbval-ignore-output``, and the cells that stop with an error on the
  skeleton (found by running the release) are tagged ``raises-exception``. nbval then checks the
  student version's structure: it runs top to bottom, failing only where the skeleton must.
  nbgrader ignores these tags (its checksums cover sources and grading metadata, not tags).

The tour notebooks (``notebooks/*.ipynb``) are executed in place, each on its own kernel: the
``jointlang`` kernel, or ``python3`` for the tour of the IPython extension, run as a Colab or VS Code
user runs it. Every run uses a fresh kernel whose working directory is the notebook's own folder
(as a student's would be), with ``JOINTLANG_SPEED=max`` so runs are not paced, and this checkout
on the Python path. Stored outputs are made deterministic: no
execution timings, no widget state, no kernel version, and a widget's model id (random in every kernel) is replaced
by one derived from the notebook path and cell, together with the object addresses in the
widget's text form. Files the solutions write (``.m`` scripts, saved arms) are ignored by git.
"""

from __future__ import annotations

import argparse
import copy
import os
import re
import shutil
import sys
import tempfile
import time
import uuid
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
SOURCE = HERE / "source"
ASSIGNMENTS = HERE / "assignments"
SOLUTIONS = HERE / "solutions"
KERNELSPECS = {"jointlang": {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"},
               "python3": {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}}
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")
PLOTS_IMAGE = REPO / "docs" / "images" / "plots.png"
STUDENT_TAGS = ("nbval-ignore-output", "raises-exception")


def tours() -> list[Path]:
    """The tour notebooks: every notebook at the top of notebooks/."""
    return sorted(HERE.glob("*.ipynb"))


def assignment_names() -> list[str]:
    """Every assignment of the course: one folder per assignment under source/."""
    return sorted(p.name for p in SOURCE.iterdir() if (p / f"{p.name}.ipynb").is_file())


def source_path(name: str) -> Path:
    return SOURCE / name / f"{name}.ipynb"


def _merged_streams(outputs: list) -> list:
    """Consecutive pieces of one stream as one output: how the kernel split its writes into
    messages depends on timing, and the stored notebook must not."""
    merged: list = []
    for output in outputs:
        last = merged[-1] if merged else None
        if (output.get("output_type") == "stream" and last is not None
                and last.get("output_type") == "stream" and last.get("name") == output.get("name")):
            last["text"] = "".join(last["text"]) + "".join(output["text"])
        else:
            merged.append(output)
    return merged


def _stable_widget_outputs(nb: nbformat.NotebookNode, relpath: str) -> None:
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = _merged_streams(cell.outputs)
    for index, cell in enumerate(nb.cells):
        for k, output in enumerate(cell.get("outputs", [])):
            data = output.get("data", {})
            if WIDGET_MIME not in data:
                continue
            data[WIDGET_MIME]["model_id"] = uuid.uuid5(uuid.NAMESPACE_URL, f"{relpath}#{index}.{k}").hex
            if "text/plain" in data:
                data["text/plain"] = _ADDRESS.sub(" at 0x0", data["text/plain"])


def _clear(nb: nbformat.NotebookNode) -> None:
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
            cell.metadata.pop("execution", None)
    nb.metadata.pop("widgets", None)


def run(nb: nbformat.NotebookNode, workdir: Path, *, allow_errors: bool, timeout: int = 600) -> None:
    """Execute a notebook in a fresh kernel of its own kind (jointlang unless it says python3)
    started in ``workdir``. Without ``allow_errors`` only cells tagged ``raises-exception`` may fail."""
    os.environ["JOINTLANG_SPEED"] = "max"
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p)
    _clear(nb)
    kernel = nb.metadata.get("kernelspec", {}).get("name", "jointlang")
    nb.metadata["kernelspec"] = dict(KERNELSPECS[kernel])
    NotebookClient(
        nb, kernel_name=kernel, timeout=timeout, allow_errors=allow_errors, record_timing=False,
        store_widget_state=False, resources={"metadata": {"path": str(workdir)}},
    ).execute()
    nb.metadata.pop("widgets", None)
    # the kernel's version: a development build's changes with every commit, so it is not stored
    nb.metadata.get("language_info", {}).pop("version", None)


def without_hidden_tests(nb: nbformat.NotebookNode) -> nbformat.NotebookNode:
    """The notebook with nbgrader's ``BEGIN HIDDEN TESTS`` ... ``END HIDDEN TESTS`` regions removed
    (nbgrader's own preprocessor, as generate_assignment uses it)."""
    from nbgrader.preprocessors import ClearHiddenTests

    ClearHiddenTests().preprocess(nb, {})
    return nb


def executed(source: Path, target: Path | None = None, *, allow_errors: bool = False,
             hidden_tests: bool = True) -> nbformat.NotebookNode:
    """``source`` run with the kernel in ``target``'s folder (its own by default), its outputs made stable;
    without ``hidden_tests`` their regions are removed before it runs (so neither code nor output is left)."""
    target = source if target is None else target
    nb = nbformat.read(source, as_version=4)
    if not hidden_tests:
        without_hidden_tests(nb)
    run(nb, target.parent, allow_errors=allow_errors)
    _stable_widget_outputs(nb, Path(os.path.relpath(target, REPO)).as_posix())
    return nb


def execute(source: Path, target: Path, *, hidden_tests: bool = True) -> float:
    """Run ``source`` with the kernel in ``target``'s folder and store the result as ``target``."""
    start = time.monotonic()
    nb = executed(source, target, hidden_tests=hidden_tests)
    nbformat.validate(nb)
    nbformat.write(nb, target)
    return time.monotonic() - start


def scratch_course(into: Path) -> Path:
    """A copy of the course root (its config and sources) to run nbgrader in, away from the repository."""
    into.mkdir(parents=True, exist_ok=True)
    shutil.copy(HERE / "nbgrader_config.py", into / "nbgrader_config.py")
    shutil.copytree(SOURCE, into / "source", dirs_exist_ok=True)
    return into


def submission(release: Path, name: str, solved: set[str], edits: dict[str, str] | None = None
               ) -> nbformat.NotebookNode:
    """A student's notebook: the release with the solution cells named in ``solved`` filled in from
    the source (by nbgrader grade id) and any cell replaced by ``edits`` (grade id or cell id -> code)."""
    solutions = {c.metadata["nbgrader"]["grade_id"]: c.source
                 for c in nbformat.read(source_path(name), as_version=4).cells
                 if c.metadata.get("nbgrader", {}).get("solution")}
    unknown = set(solved) - set(solutions)
    if unknown:
        raise ValueError(f"{name} has no solution cells {sorted(unknown)}")
    nb = nbformat.read(release, as_version=4)
    for cell in nb.cells:
        key = cell.metadata.get("nbgrader", {}).get("grade_id")
        if key in solved:
            cell.source = solutions[key]
        for k in (key, cell.get("id")):
            if edits and k in edits:
                cell.source = edits[k]
    return nb


def releases(names: list[str], into: Path) -> dict[str, Path]:
    """nbgrader's student release of each assignment, generated in a scratch copy of the course
    (``into``) so the repository's notebooks/ gets no gradebook or release folder."""
    from nbgrader.apps import NbGraderAPI
    from nbgrader.coursedir import CourseDirectory
    from traitlets.config.loader import PyFileConfigLoader

    scratch_course(into)
    config = PyFileConfigLoader("nbgrader_config.py", path=str(into)).load_config()
    config.CourseDirectory.root = str(into)
    config.CourseDirectory.db_url = f"sqlite:///{into / 'gradebook.db'}"
    api = NbGraderAPI(CourseDirectory(config=config), config=config)
    found = {}
    for name in names:
        result = api.generate_assignment(name, force=True)
        if not result["success"]:
            raise SystemExit(f"nbgrader generate_assignment {name} failed:\n{result.get('log', '')}")
        found[name] = into / "release" / name / f"{name}.ipynb"
    return found


def student_version(release: Path, target: Path) -> float:
    """The release as shipped in notebooks/assignments/: no outputs, with the nbval tags."""
    start = time.monotonic()
    shipped = nbformat.read(release, as_version=4)
    ran = copy.deepcopy(shipped)
    with tempfile.TemporaryDirectory() as scratch:    # anything the skeleton writes stays out of the repo
        run(ran, Path(scratch), allow_errors=True)
    for cell, result in zip(shipped.cells, ran.cells):
        if cell.cell_type != "code":
            continue
        tags = [t for t in cell.metadata.get("tags", []) if t not in STUDENT_TAGS]
        tags.append("nbval-ignore-output")
        if any(out.output_type == "error" for out in result.outputs):
            tags.append("raises-exception")
        cell.metadata["tags"] = tags
    _clear(shipped)
    shipped.metadata["kernelspec"] = dict(KERNELSPECS["jointlang"])
    shipped.metadata["language_info"] = ran.metadata["language_info"]
    nbformat.validate(shipped)
    nbformat.write(shipped, target)
    return time.monotonic() - start


def plots_image(target: Path = PLOTS_IMAGE) -> Path:
    """The README's plot: both joints of the paper's Assignment 1 (examples/assignment1.jc)."""
    from jointlang_kernel.robot.plots import joints_figure
    from jointlang_kernel.session import Session

    session = Session("two_link_planar", write=lambda text: None, display=lambda obj: None,
                      workdir=REPO, warn=lambda text: None)
    session.execute((REPO / "examples" / "assignment1.jc").read_text(), "assignment1.jc")
    figure = joints_figure(session.robot.recording)
    target.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(target, format="png", metadata={"Software": None})
    return target


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("which", nargs="*", help="assignment names or tour notebook paths (default: all)")
    parser.add_argument("--no-image", action="store_true", help="do not redraw docs/images/plots.png")
    args = parser.parse_args(argv)
    known = assignment_names()
    names = [w for w in args.which if w in known]
    tour_paths = [Path(w).resolve() for w in args.which if w not in known]
    if not args.which:
        names, tour_paths = known, tours()
    total, count = 0.0, 0
    for path in tour_paths:
        seconds = execute(path, path)
        total, count = total + seconds, count + 1
        print(f"{os.path.relpath(path)}: {seconds:.1f} s")
    with tempfile.TemporaryDirectory() as course:
        released = releases(names, Path(course)) if names else {}
        for name in names:
            solution = SOLUTIONS / f"{name}.ipynb"
            built = [(solution, execute(source_path(name), solution, hidden_tests=False)),
                     (ASSIGNMENTS / f"{name}.ipynb", student_version(released[name], ASSIGNMENTS / f"{name}.ipynb"))]
            for target, seconds in built:
                total, count = total + seconds, count + 1
                print(f"{os.path.relpath(target)}: {seconds:.1f} s")
    if not args.which and not args.no_image and (REPO / "examples" / "assignment1.jc").is_file():
        # only in the repository: a course copied elsewhere has no examples/ beside it
        print(f"{os.path.relpath(plots_image())} redrawn")
    print(f"{count} notebook(s) in {total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
