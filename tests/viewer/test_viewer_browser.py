"""The arm view in a real browser: JupyterLab and Notebook 7, the jointlang kernel, headless Chromium.

Starts JupyterLab on loopback with temporary notebooks, opens them in Debian's
Chromium through Playwright, runs ``%arm two_link_planar`` + ``%view``, a short
program (paced at %speed 1), a limit-switch trip and ``%export html``, and checks
from screenshots that the canvas shows the arm, that frames arrive during the run,
that the picture changes when the program moves it, when a slider is dragged and
when the eye is turned, that the trip's message sits over the arm until the arm is
moved back, and that the exported page renders and scrubs offline.  Screenshots
are kept under ``artifacts/viewer/``.  In CI (CI=true) a missing Chromium fails
the test; only elsewhere is it skipped.
"""

from __future__ import annotations

import os
import shutil
import time

import numpy as np
import pytest

from lab_harness import REPO, chromium_page, jupyterlab, notebook_json, png_pixels

pytestmark = pytest.mark.timeout(300)

ARTIFACTS = REPO / "artifacts" / "viewer"

PROGRAM = """// the paper's Assignment 1: from (0, 180) to (90, 0) degrees in 3 s, at rest at both ends
Trace(1);
matrix c1 = [0; 60; -20];
matrix c2 = [0; -120; 40];
PushJointPoly(1, c1, 3);
PushJointPoly(2, c2, 3);
StartTimer();
"""

TRIP = """%pose 0 180
matrix up = [30];
PushJointPoly(2, up, 2);  // the elbow turns on past its 190 degree limit
StartTimer();
"""

CHECK = 'printf("q = %.4f %.4f\\n", GetJointAngle(1), GetJointAngle(2));'

CELLS = ["%arm two_link_planar\n%speed 1\n%view", PROGRAM, CHECK, "%export html replay.html", TRIP, "%pose 0 170"]


def _expected_pose_text() -> str:
    """What CHECK prints when nothing but the program moved the arm."""
    from jointlang_kernel.session import Session

    session = Session(write=lambda text: None)
    session.execute(PROGRAM, cell=True)
    q = session.robot.q
    return f"q = {q[0]:.4f} {q[1]:.4f}"


def _chromium() -> str:
    found = shutil.which("chromium")
    if found is None:
        if os.environ.get("CI", "").strip().lower() == "true":
            pytest.fail("chromium is not installed: the browser test must run in CI (.ci/run installs it)")
        pytest.skip("chromium is not installed (the browser test runs in CI)")
    return found


def arm_pixels(png: bytes) -> int:
    """How many pixels show the arm's orange links (the background is a blue gradient)."""
    px = png_pixels(png)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    return int(np.count_nonzero((r > 170) & (g > 60) & (g < 200) & (b < 110)))


def changed_pixels(a: bytes, b: bytes) -> int:
    pa, pb = png_pixels(a), png_pixels(b)
    assert pa.shape == pb.shape
    return int(np.count_nonzero(np.abs(pa - pb).max(axis=-1) > 48))


def _save(name: str, png: bytes) -> None:
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    (ARTIFACTS / name).write_bytes(png)


def _start_cell(page, index: int) -> None:
    """Start running notebook cell ``index`` (without waiting for it)."""
    page.evaluate(
        """async (i) => {
            const panel = window.jupyterapp.shell.currentWidget;
            panel.content.activeCellIndex = i;
            window.jupyterapp.commands.execute('notebook:run-cell');
        }""",
        index,
    )


def _run_cell(page, index: int, timeout: float = 90.0) -> None:
    """Run notebook cell ``index`` and wait until the kernel has finished it."""
    _start_cell(page, index)
    _wait_for_cell(page, index, timeout)


def _wait_for_cell(page, index: int, timeout: float = 90.0) -> None:
    page.wait_for_function(
        """(i) => {
            const panel = window.jupyterapp.shell.currentWidget;
            const cell = panel.content.widgets[i];
            return cell.model.executionCount !== null && panel.sessionContext.session
                && panel.sessionContext.session.kernel.status === 'idle';
        }""",
        arg=index,
        timeout=timeout * 1000,
    )


def _wait_for_kernel(page) -> None:
    """Wait until the open notebook (JupyterLab or Notebook 7) has its jointlang kernel."""
    page.wait_for_function(
        "window.jupyterapp && window.jupyterapp.shell.currentWidget"
        " && window.jupyterapp.shell.currentWidget.sessionContext"
        " && window.jupyterapp.shell.currentWidget.sessionContext.session"
        " && window.jupyterapp.shell.currentWidget.sessionContext.session.kernel",
        timeout=90_000,
    )


def _view_shot(page) -> bytes:
    page.wait_for_timeout(1200)  # let meshcat render the last commands
    return page.locator(".jointlang-arm-view-box").first.screenshot()


@pytest.fixture(scope="module")
def lab():
    """One JupyterLab server (and its kernels) for the module, always stopped at the end."""
    chromium = _chromium()
    with jupyterlab() as server:
        server.chromium = chromium
        yield server


def test_arm_view_renders_moves_and_exports_in_jupyterlab(lab):
    started = time.monotonic()
    (lab.root / "arm.ipynb").write_text(notebook_json(CELLS, "jointlang", "jointlang"))
    with chromium_page(lab.chromium) as page:
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(lab.url("lab/tree/arm.ipynb"))
        _wait_for_kernel(page)

        # %arm + %view: the viewer appears and draws the arm at home (folded back, 0 and 180 deg)
        _run_cell(page, 0)
        page.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
        page.wait_for_function("!document.querySelector('.jointlang-arm-view-status')", timeout=60_000)
        home = _view_shot(page)
        _save("1-view-home.png", home)
        assert arm_pixels(home) > 400, "the arm's links are not on the canvas"
        sliders = page.locator(".jointlang-view-panel .jointlang-joint-slider")
        assert sliders.count() == 2

        # the program moves the arm to (90, 0) in 3 s at %speed 1: frames arrive during the run
        _start_cell(page, 1)
        page.wait_for_function(
            "window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === 'busy'", timeout=30_000)
        live = []
        for i in range(3):
            page.wait_for_timeout(700)
            live.append(page.locator(".jointlang-arm-view-box").first.screenshot())
            if i == 1:
                _save("2-panel-during-program.png", page.locator(".jointlang-view-panel").first.screenshot())
        _wait_for_cell(page, 1)
        moved = _view_shot(page)
        _save("2-view-during-program.png", live[1])
        assert all(changed_pixels(a, b) > 300 for a, b in zip(live, live[1:])), "no frames during the run"
        _save("2-view-after-program.png", moved)
        assert arm_pixels(moved) > 400
        assert changed_pixels(home, moved) > 1500, "the program's motion did not reach the view"

        # the sliders follow the run's end without moving the arm (no echo of their snapped values)
        _run_cell(page, 2)
        printed = page.evaluate(
            "window.jupyterapp.shell.currentWidget.content.widgets[2].node"
            ".querySelector('.jp-OutputArea-output').innerText")
        assert printed.strip() == _expected_pose_text()

        # dragging the shoulder slider moves the arm
        readout_before = page.locator(".jointlang-readout").first.inner_text()
        handle = page.locator(".jointlang-view-panel .jointlang-joint-slider .noUi-handle").first
        box = handle.bounding_box()
        assert box is not None
        page.mouse.move(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
        page.mouse.down()
        page.mouse.move(box["x"] + box["width"] / 2 - 90, box["y"] + box["height"] / 2, steps=8)
        page.mouse.up()
        page.wait_for_function(
            "(before) => document.querySelector('.jointlang-readout').innerText !== before",
            arg=readout_before,
            timeout=30_000,
        )
        dragged = _view_shot(page)
        _save("3-view-after-slider.png", dragged)
        _save("3-panel.png", page.locator(".jointlang-view-panel").first.screenshot())
        assert changed_pixels(moved, dragged) > 800, "dragging the slider did not move the drawn arm"

        # the eye turns around the arm: dragging on the canvas orbits the camera
        canvas = page.locator(".jointlang-arm-view canvas").first.bounding_box()
        assert canvas is not None
        cx, cy = canvas["x"] + canvas["width"] * 0.3, canvas["y"] + canvas["height"] * 0.7
        page.mouse.move(cx, cy)
        page.mouse.down()
        page.mouse.move(cx + 160, cy - 40, steps=10)
        page.mouse.up()
        orbited = _view_shot(page)
        _save("3-view-orbited.png", orbited)
        assert changed_pixels(dragged, orbited) > 1500, "dragging on the canvas did not turn the view"

        # %export html writes the replay page
        _run_cell(page, 3)
        exported = lab.root / "replay.html"
        assert exported.is_file()

        # a limit-switch trip puts its message over the arm until the arm is moved back
        _run_cell(page, 4)
        overlay = page.locator(".jointlang-arm-view-overlay").first
        try:
            page.wait_for_function(
                "document.querySelector('.jointlang-arm-view-overlay').textContent.includes('limit switch')",
                timeout=30_000,
            )
        except Exception:
            outputs = page.evaluate(
                "[...document.querySelectorAll('.jp-Cell')].slice(4).map(c => c.innerText.slice(-600)).join('\\n----\\n')")
            raise AssertionError(f"no limit-switch overlay; the cells show:\n{outputs}") from None
        assert overlay.is_visible()
        assert "joint 2" in overlay.inner_text()
        _save("4-view-limit-trip.png", page.locator(".jointlang-arm-view-box").first.screenshot())
        _run_cell(page, 5)
        page.wait_for_function(
            "getComputedStyle(document.querySelector('.jointlang-arm-view-overlay')).display === 'none'",
            timeout=30_000,
        )
        assert not errors, f"page errors: {errors}"

        # the exported page renders offline, with no kernel, in the same browser
        page.context.set_offline(True)
        offline = page.context.new_page()
        requests: list[str] = []
        offline.on("request", lambda req: requests.append(req.url))
        offline.goto(exported.as_uri())
        offline.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)
        offline.wait_for_timeout(800)
        start = offline.locator("#jointlang-box").screenshot()
        offline.evaluate(
            "() => { const s = document.getElementById('jointlang-scrub'); s.value = s.max;"
            " s.dispatchEvent(new Event('input')); }"
        )
        offline.wait_for_timeout(800)
        end = offline.locator("#jointlang-box").screenshot()
        _save("5-export-start.png", start)
        _save("5-export-end.png", end)
        assert arm_pixels(start) > 400 and arm_pixels(end) > 400
        assert changed_pixels(start, end) > 1500, "scrubbing the exported replay did not move the arm"
        assert all(url.startswith("file:") for url in requests), requests
        offline.close()
    elapsed = time.monotonic() - started
    (ARTIFACTS / "timing.txt").write_text(f"browser test: {elapsed:.1f} s\n")


def test_notebook_7_shows_a_run_live_in_the_cell_that_opens_the_view(lab):
    """`%view` and the program in one cell: the kernel is busy the whole time, yet the view
    starts (the first widget carries the viewer bundle) and shows the scene and the frames."""
    cells = ["%arm two_link_planar\n%speed 0.5\n%view\n" + PROGRAM]  # a 6 s run
    (lab.root / "nb7.ipynb").write_text(notebook_json(cells, "jointlang", "jointlang"))
    with chromium_page(lab.chromium) as page:
        page.goto(lab.url("notebooks/nb7.ipynb"))
        _wait_for_kernel(page)
        _start_cell(page, 0)
        page.wait_for_function(
            "document.querySelector('.jointlang-arm-view canvas')"
            " && !document.querySelector('.jointlang-arm-view-status')",
            timeout=60_000,
        )
        busy = "document.querySelector('.jointlang-view-panel').innerText.includes('(running)')"
        live = []
        for _ in range(3):
            page.wait_for_timeout(600)
            live.append((page.evaluate(busy), page.locator(".jointlang-arm-view-box").first.screenshot()))
        _wait_for_cell(page, 0)
        done = _view_shot(page)
        _save("6-notebook7-during-run.png", live[1][1])
        _save("7-notebook7-after-run.png", done)
        assert live[1][0], "the panel did not report the run in progress"
        assert all(arm_pixels(shot) > 400 for _, shot in live), "the arm is missing while the cell runs"
        assert changed_pixels(live[0][1], live[1][1]) > 300, "no frames during the run"
        assert arm_pixels(done) > 400
