"""The arm view from a Python notebook: JupyterLab's own Python kernel, ``%load_ext jointlang_kernel``,
``%%jointlang`` cells, headless Chromium.  The same anywidget as in the JointLang kernel draws the arm
and moves it during a paced run; Python then reads that run.  Screenshots go to
``artifacts/viewer/python-*.png``."""

from __future__ import annotations

import pytest

from lab_harness import chromium_page, jupyterlab, notebook_json, wait_for_kernel
from test_viewer_browser import (ARTIFACTS, PROGRAM, _chromium, _run_cell, _start_cell, _view_shot, _wait_for_cell,
                                 arm_pixels, changed_pixels)

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

CELLS = [
    "%load_ext jointlang_kernel",
    "%%jointlang\n%arm two_link_planar\n%speed 0.5\n%view",
    "%%jointlang --out run\n" + PROGRAM,
    "print(type(run.pos).__name__, run.pos.shape, run.pos[-1].round(1).tolist())",
]


KERNEL = "window.jupyterapp.shell.currentWidget.sessionContext.session.kernel"


def _output_text(page, index: int) -> str:
    return page.evaluate(
        "(i) => window.jupyterapp.shell.currentWidget.content.widgets[i].node"
        ".querySelector('.jp-OutputArea-output').innerText", index)


def test_a_jointlang_view_renders_and_moves_in_jupyterlabs_python_kernel():
    chromium = _chromium()
    with jupyterlab() as lab, chromium_page(chromium) as page:
        (lab.root / "python.ipynb").write_text(notebook_json(CELLS, "python3", "python"))
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(lab.url("lab/tree/python.ipynb"))
        wait_for_kernel(page)
        assert page.evaluate(f"{KERNEL}.name") == "python3"

        _run_cell(page, 0)
        _run_cell(page, 1)
        page.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
        page.wait_for_function("!document.querySelector('.jointlang-arm-view-status')", timeout=60_000)
        home = _view_shot(page)
        ARTIFACTS.mkdir(parents=True, exist_ok=True)
        (ARTIFACTS / "python-1-home.png").write_bytes(home)
        assert arm_pixels(home) > 400, "the arm's links are not on the canvas"

        # the 3 s program at %speed 0.5 takes 6 s: pictures taken while the Python kernel is busy
        # with it show the arm between its home and its end
        _start_cell(page, 2)
        page.wait_for_function(f"{KERNEL}.status === 'busy'", timeout=30_000)
        during = []
        while len(during) < 12:
            page.wait_for_timeout(300)
            shot = page.locator(".jointlang-arm-view-box").first.screenshot()
            if page.evaluate(f"{KERNEL}.status") != "busy":
                break
            during.append(shot)
        _wait_for_cell(page, 2)
        moved = _view_shot(page)
        (ARTIFACTS / "python-3-after.png").write_bytes(moved)
        assert arm_pixels(moved) > 400
        assert changed_pixels(home, moved) > 1500, "the program's motion did not reach the view"
        between = [shot for shot in during if changed_pixels(home, shot) > 300 and changed_pixels(shot, moved) > 300]
        assert between, f"none of the {len(during)} pictures taken during the run shows the arm moving"
        (ARTIFACTS / "python-2-during.png").write_bytes(between[0])

        # the run that moved the view is the one Python reads: from (0, 180) to near (90, 0) degrees
        # (the acceleration limit holds the joints back a little, as the sliders show)
        _run_cell(page, 3)
        assert _output_text(page, 3).strip() == "ndarray (31, 2) [89.9, 0.2]"
        assert not errors, f"page errors: {errors}"
