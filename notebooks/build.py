"""(Re)execute the course notebooks in place, so their stored outputs are the ones
``pytest --nbval`` compares against, and redraw the README's joint plot.

    python notebooks/build.py                 # every notebook, then docs/images/plots.png
    python notebooks/build.py notebooks/solutions/03_simple_trajectory.ipynb

Each notebook runs top to bottom in a fresh ``jointlang`` kernel whose working
directory is the notebook's own folder (as a student's would be), with
``JOINTLANG_SPEED=max`` so runs are not paced. Only cells tagged
``raises-exception`` may end in an error; any other error stops the build.

The stored outputs are made deterministic: no execution timings, no widget state,
and a widget's model id (random in every kernel, and meaningless without the
state) is replaced by one derived from the notebook path and cell, together with
the object addresses in the widget's text form. Files the cells write (``.m``
scripts, saved arms) land beside the notebook and are ignored by git
(``notebooks/.gitignore``).
"""

from __future__ import annotations

import argparse
import os
import re
import sys
import time
import uuid
from pathlib import Path

import nbformat
from nbclient import NotebookClient

HERE = Path(__file__).resolve().parent
REPO = HERE.parent
KERNEL_NAME = "jointlang"
KERNELSPEC = {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")
PLOTS_IMAGE = REPO / "docs" / "images" / "plots.png"


def notebooks() -> list[Path]:
    """Every course notebook: the tours first, then the assignments and their solutions."""
    found = sorted(HERE.glob("*.ipynb"))
    for folder in ("assignments", "solutions"):
        found += sorted((HERE / folder).glob("*.ipynb"))
    return found


def _stable_widget_outputs(nb: nbformat.NotebookNode, relpath: str) -> None:
    for index, cell in enumerate(nb.cells):
        for k, output in enumerate(cell.get("outputs", [])):
            data = output.get("data", {})
            if WIDGET_MIME not in data:
                continue
            data[WIDGET_MIME]["model_id"] = uuid.uuid5(uuid.NAMESPACE_URL, f"{relpath}#{index}.{k}").hex
            if "text/plain" in data:
                data["text/plain"] = _ADDRESS.sub(" at 0x0", data["text/plain"])


def execute(path: Path, *, timeout: int = 600) -> float:
    """Run one notebook in place; returns the seconds it took."""
    os.environ["JOINTLANG_SPEED"] = "max"
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
            cell.metadata.pop("execution", None)
    nb.metadata["kernelspec"] = dict(KERNELSPEC)
    nb.metadata.pop("widgets", None)
    start = time.monotonic()
    client = NotebookClient(
        nb,
        kernel_name=KERNEL_NAME,
        timeout=timeout,
        allow_errors=False,          # raises-exception cells are still allowed to fail
        record_timing=False,
        store_widget_state=False,
        resources={"metadata": {"path": str(path.parent)}},
    )
    client.execute()
    nb.metadata.pop("widgets", None)
    _stable_widget_outputs(nb, Path(os.path.relpath(path, REPO)).as_posix())
    nbformat.validate(nb)
    nbformat.write(nb, path)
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
    parser.add_argument("notebooks", nargs="*", type=Path, help="notebooks to run (default: all)")
    parser.add_argument("--no-image", action="store_true", help="do not redraw docs/images/plots.png")
    args = parser.parse_args(argv)
    paths = [p.resolve() for p in args.notebooks] or notebooks()
    total = 0.0
    for path in paths:
        seconds = execute(path)
        total += seconds
        print(f"{os.path.relpath(path)}: {seconds:.1f} s")
    if not args.notebooks and not args.no_image:
        print(f"{os.path.relpath(plots_image())} redrawn")
    print(f"{len(paths)} notebook(s) in {total:.1f} s")
    return 0


if __name__ == "__main__":
    sys.exit(main())
