"""Run notebooks/07_jointlang_in_python.ipynb on the ``python3`` kernel with nbclient, as a
Colab or VS Code user would; ``python tests/extension/notebook_07.py`` stores its outputs
(the ones ``pytest --nbval`` compares against), made deterministic as notebooks/build.py does."""

from __future__ import annotations

import os
import re
import sys
import uuid
from pathlib import Path

import nbformat
from nbclient import NotebookClient

REPO = Path(__file__).resolve().parents[2]
NOTEBOOK = REPO / "notebooks" / "07_jointlang_in_python.ipynb"
KERNELSPEC = {"name": "python3", "display_name": "Python 3 (ipykernel)", "language": "python"}
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"
_ADDRESS = re.compile(r" at 0x[0-9a-fA-F]+")


def execute(path: Path = NOTEBOOK, *, allow_errors: bool = False) -> nbformat.NotebookNode:
    """The notebook run top to bottom in a fresh python3 kernel working in its folder
    (runs unpaced); only cells tagged ``raises-exception`` may fail unless ``allow_errors``."""
    os.environ["JOINTLANG_SPEED"] = "max"
    os.environ["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), os.environ.get("PYTHONPATH", "")) if p)
    nb = nbformat.read(path, as_version=4)
    for cell in nb.cells:
        if cell.cell_type == "code":
            cell.outputs = []
            cell.execution_count = None
            cell.metadata.pop("execution", None)
    nb.metadata["kernelspec"] = dict(KERNELSPEC)
    nb.metadata.pop("widgets", None)
    NotebookClient(nb, kernel_name="python3", timeout=300, allow_errors=allow_errors, record_timing=False,
                   store_widget_state=False, resources={"metadata": {"path": str(path.parent)}}).execute()
    nb.metadata.pop("widgets", None)
    relpath = Path(os.path.relpath(path, REPO)).as_posix()
    for index, cell in enumerate(nb.cells):
        for k, output in enumerate(cell.get("outputs", [])):
            data = output.get("data", {})
            if WIDGET_MIME in data:
                data[WIDGET_MIME]["model_id"] = uuid.uuid5(uuid.NAMESPACE_URL, f"{relpath}#{index}.{k}").hex
                data["text/plain"] = _ADDRESS.sub(" at 0x0", data.get("text/plain", ""))
    return nb


if __name__ == "__main__":
    notebook = execute()
    nbformat.validate(notebook)
    nbformat.write(notebook, NOTEBOOK)
    print(f"stored the outputs of {NOTEBOOK.relative_to(REPO)}", file=sys.stderr)
