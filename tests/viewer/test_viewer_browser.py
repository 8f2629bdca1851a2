"""The arm view in a real browser: JupyterLab and Notebook 7, the jointlang kernel, headless Chromium.

Starts JupyterLab on loopback with temporary notebooks, opens them in Debian's
Chromium through Playwright, runs ``%arm two_link_planar`` + ``%view``, a short
program (paced at %speed 0.5), a limit-switch trip and ``%export html``, and checks
from screenshots that the canvas shows the arm, that frames arrive during the run,
that the picture changes when the program moves it, when a slider is dragged and
when the eye is turned, that the trip's message sits over the arm until the arm is
moved back, and that the exported page renders and scrubs offline.

Then every other order of events a course produces, each checked from
screenshots taken *during* a paced run (the arm is on the canvas and the picture
changes between frames): the page reloaded mid-session and Run All (the time from
Run All to the first moving frame is printed), a fresh page on a kernel that
already showed views, the same notebook in a second tab, a view first shown by
the cell that runs a long program (JupyterLab and Notebook 7), and the lecture
page of the saved notebook opened from ``file://`` with the network cut.
Screenshots are kept in the artifacts folder's ``viewer/`` (tests/support/artifacts.py).  In CI
(CI=true) a missing Chromium fails the test; only elsewhere is it skipped (tests/support/tools.py).
"""

from __future__ import annotations

import os
import subprocess
import sys
import time

import pytest
from artifacts import artifacts
from tools import needed

from lab_harness import REPO, arm_pixels, changed_pixels, chromium_page, jupyterlab, notebook_json, wait_for_kernel

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

ARTIFACTS = artifacts("viewer")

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

CELLS = ["%arm two_link_planar\n%speed 0.5\n%view", PROGRAM, CHECK, "%export html replay.html", TRIP, "%pose 0 170"]


def _expected_pose_text() -> str:
    """What CHECK prints when nothing but the program moved the arm."""
    from jointlang_kernel.session import Session

    session = Session(write=lambda text: None)
    session.execute(PROGRAM, cell=True)
    q = session.robot.q
    return f"q = {q[0]:.4f} {q[1]:.4f}"


def _chromium() -> str:
    return needed("chromium")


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


def _open_and_show_the_view(page, url: str) -> list[str]:
    """Open a notebook, run its first cell (%arm and %view) and wait until the view has drawn;
    the page's JavaScript errors from then on, collected in the list returned."""
    errors: list[str] = []
    page.on("pageerror", lambda exc: errors.append(str(exc)))
    page.goto(url)
    wait_for_kernel(page)
    _run_cell(page, 0)
    page.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
    page.wait_for_function("!document.querySelector('.jointlang-arm-view-status')", timeout=60_000)
    return errors


def _open_offline(page, exported):
    """The exported page opened from file:// in a new tab of the same browser with the network cut
    (and everything but file: refused); the tab and the list of URLs it requested."""
    page.context.set_offline(True)
    offline = page.context.new_page()
    offline.route(lambda url: not url.startswith("file:"), lambda route: route.abort())
    requests: list[str] = []
    offline.on("request", lambda req: requests.append(req.url))
    offline.goto(exported.as_uri())
    offline.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)
    offline.wait_for_timeout(800)
    return offline, requests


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
        # %arm + %view: the viewer appears and draws the arm at home (folded back, 0 and 180 deg)
        errors = _open_and_show_the_view(page, lab.url("lab/tree/arm.ipynb"))
        home = _view_shot(page)
        _save("1-view-home.png", home)
        assert arm_pixels(home) > 400, "the arm's links are not on the canvas"
        sliders = page.locator(".jointlang-view-panel .jointlang-joint-slider")
        assert sliders.count() == 2

        # the program moves the arm to (90, 0) in 3 s, shown in 6 s at %speed 0.5: frames arrive during the run
        _start_cell(page, 1)
        _assert_moving(page, "2-view-during-program", gap_ms=500)
        _wait_for_cell(page, 1)
        moved = _view_shot(page)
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
        track = page.locator(".jointlang-view-panel .jointlang-joint-slider .jointlang-joint-input").first
        box = track.bounding_box()
        assert box is not None
        thumb_x = box["x"] + box["width"] * (90.0 + 190.0) / 380.0  # the shoulder at 90 deg of [-190, 190]
        page.mouse.move(thumb_x, box["y"] + box["height"] / 2)
        page.mouse.down()
        page.mouse.move(thumb_x - 60, box["y"] + box["height"] / 2, steps=8)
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
        offline, requests = _open_offline(page, exported)
        start = offline.locator(".jointlang-replay-box").screenshot()
        offline.evaluate(
            "() => { const s = document.querySelector('.jointlang-scrub'); s.value = s.max;"
            " s.dispatchEvent(new Event('input')); }"
        )
        offline.wait_for_timeout(800)
        end = offline.locator(".jointlang-replay-box").screenshot()
        _save("5-export-start.png", start)
        _save("5-export-end.png", end)
        assert arm_pixels(start) > 400 and arm_pixels(end) > 400
        assert changed_pixels(start, end) > 1500, "scrubbing the exported replay did not move the arm"
        assert all(url.startswith("file:") for url in requests), requests
        offline.close()
    _timing(f"renders, moves and exports in JupyterLab: {time.monotonic() - started:.1f} s")



def _timing(line: str) -> None:
    """Print a measured figure and keep it with the screenshots."""
    print(line)
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    with open(ARTIFACTS / "timing.txt", "a", encoding="utf-8") as out:
        out.write(line + "\n")


PACED = ["%arm two_link_planar\n%speed 0.25\n%view", PROGRAM]  # the program runs 12 s


def _run_all(page) -> None:
    """Start Run All (without waiting for the command's promise, which ends with the last cell)."""
    page.evaluate("() => { window.jupyterapp.commands.execute('notebook:run-all-cells'); }")


def _wait_for_idle(page) -> None:
    """Wait until the open notebook's kernel is there and idle."""
    page.wait_for_function(
        "(() => { const w = window.jupyterapp && window.jupyterapp.shell.currentWidget;"
        " const s = w && w.sessionContext && w.sessionContext.session;"
        " return !!(s && s.kernel && s.kernel.status === 'idle'); })()", timeout=90_000)


def _view_box(page, index: int = 0):
    return page.locator(".jointlang-arm-view-box").nth(index)


def _running(page, index: int) -> bool:
    return page.locator(".jointlang-view-panel").nth(index).filter(has_text="(running)").count() > 0


def _assert_moving(page, name: str, *, index: int = 0, shots: int = 3, gap_ms: int = 600) -> None:
    """Screenshots of view ``index`` during the run: the arm is drawn and the picture changes.

    Only shots the panel still called running once they were taken count, so a slow machine that
    takes fewer shots before the run ends does not turn into a false alarm."""
    page.locator(".jointlang-view-panel").nth(index).filter(has_text="(running)").wait_for(timeout=60_000)
    live = []
    while len(live) < shots:
        page.wait_for_timeout(gap_ms)
        shot = _view_box(page, index).screenshot()
        if not _running(page, index):
            break
        live.append(shot)
    assert len(live) >= 2, f"{name}: the run ended before two frames were seen ({len(live)} shot(s))"
    _save(f"{name}.png", live[1])
    assert all(arm_pixels(shot) > 400 for shot in live), f"{name}: the arm is missing from the canvas during the run"
    assert all(changed_pixels(a, b) > 300 for a, b in zip(live, live[1:])), f"{name}: no frames during the run"


def _first_moving_frame(page, started: float, timeout: float = 30.0) -> float:
    """Seconds from ``started`` until the view shows the arm in a picture that differs from the one before."""
    before = None
    while time.monotonic() - started < timeout:
        box = _view_box(page)
        if box.count() and page.evaluate("!!document.querySelector('.jointlang-arm-view canvas')"):
            try:
                shot = box.screenshot(timeout=5_000)
            except Exception:  # the output was replaced while Run All cleared it
                before = None
                continue
            if before is not None and arm_pixels(shot) > 400 and changed_pixels(before, shot) > 300:
                return time.monotonic() - started
            before = shot if arm_pixels(shot) > 400 else None
        page.wait_for_timeout(100)
    raise AssertionError(f"no moving frame within {timeout:.0f} s of Run All")


def test_every_order_of_events_shows_the_run_live(lab):
    """Reload then Run All; a fresh page on a kernel with views; a second tab; then the lecture page."""
    started = time.monotonic()
    (lab.root / "orders.ipynb").write_text(notebook_json(PACED, "jointlang", "jointlang"))
    with chromium_page(lab.chromium) as page:
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(lab.url("lab/tree/orders.ipynb") + "&reset")
        _wait_for_idle(page)

        # fresh page, fresh kernel
        _run_all(page)
        page.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
        _assert_moving(page, "8-fresh-page-fresh-kernel")
        _wait_for_cell(page, 1)
        page.evaluate("window.jupyterapp.commands.execute('docmanager:save')")

        # the page reloaded mid-session (the kernel has shown views), then Run All
        page.reload()
        _wait_for_idle(page)
        clicked = time.monotonic()
        _run_all(page)
        first = _first_moving_frame(page, clicked)
        _timing(f"reloaded page, Run All -> first moving frame: {first:.2f} s")
        _assert_moving(page, "9-reloaded-run-all")
        _wait_for_cell(page, 1)

        # the same notebook in a second tab: its own Run All moves its view, and the first tab's
        # view (still live in the kernel) follows the same run
        second = page.context.new_page()
        second.on("pageerror", lambda exc: errors.append(str(exc)))
        second.goto(lab.url("lab/tree/orders.ipynb") + "&reset")
        _wait_for_idle(second)
        _run_all(second)
        second.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
        _assert_moving(second, "10-second-tab")
        page.bring_to_front()  # a hidden tab gets no animation frames
        _assert_moving(page, "10-first-tab-during-second-tabs-run", shots=2)
        second.bring_to_front()
        _wait_for_cell(second, 1)
        second.evaluate("window.jupyterapp.commands.execute('docmanager:save')")
        second.wait_for_timeout(1500)
        second.close()

        # a fresh page on a kernel that already showed views: the old outputs' views come back
        # from the kernel, and a new run moves them
        fresh = page.context.new_page()
        fresh.on("pageerror", lambda exc: errors.append(str(exc)))
        page.close()
        fresh.goto(lab.url("lab/tree/orders.ipynb") + "&reset")
        wait_for_kernel(fresh)
        fresh.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
        fresh.wait_for_function("!document.querySelector('.jointlang-arm-view-status')", timeout=60_000)
        _start_cell(fresh, 1)
        _assert_moving(fresh, "11-fresh-page-old-kernel")
        _wait_for_cell(fresh, 1)
        assert not errors, f"page errors: {errors}"
        fresh.evaluate("window.jupyterapp.commands.execute('docmanager:save')")
        fresh.wait_for_timeout(1500)

        # the saved notebook keeps a stored view per %view; its lecture page replays them offline
        saved = lab.root / "orders.ipynb"
        lecture = lab.root / "orders-lecture.html"
        subprocess.run([sys.executable, "-m", "jupyter", "nbconvert", "--to",
                        "jointlang_kernel.viewer.lecture.ReplayHTMLExporter", str(saved), "--output", str(lecture)],
                       check=True, capture_output=True, env={**os.environ, "PYTHONPATH": str(REPO)})
        fresh.context.set_offline(True)
        offline = fresh.context.new_page()
        requests: list[str] = []
        offline.on("request", lambda req: requests.append(req.url))
        offline.route(lambda url: not url.startswith("file:"), lambda route: route.abort())
        offline.goto(lecture.as_uri())
        offline.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)
        players = offline.locator(".jointlang-replay")
        assert players.count() >= 1
        for k in range(players.count()):
            player = players.nth(k)
            assert player.get_attribute("data-jointlang-ready") == "1"
            player.scroll_into_view_if_needed()
            offline.wait_for_timeout(500)
            start = player.locator(".jointlang-replay-box").screenshot()
            player.locator(".jointlang-play").click()
            player.locator(".jointlang-play", has_text="Pause").wait_for(timeout=30_000)
            offline.wait_for_timeout(400)
            playing = player.locator(".jointlang-replay-box").screenshot()
            duration = float(player.locator(".jointlang-scrub").get_attribute("max"))
            # three.js plays in wall time; the button reads Play again once the replay reached its end
            player.locator(".jointlang-play", has_text="Play").wait_for(timeout=60_000)
            offline.wait_for_timeout(400)  # let meshcat draw the last frame
            end = player.locator(".jointlang-replay-box").screenshot()
            clock = player.locator(".jointlang-time").inner_text()
            _save(f"12-lecture-view-{k}.png", playing)
            assert clock == f"t = {duration:.2f} s", f"lecture view {k}: the clock did not end at the run's end"
            assert all(arm_pixels(shot) > 150 for shot in (start, playing, end)), f"lecture view {k}: no arm"
            assert changed_pixels(start, playing) > 100, f"lecture view {k}: no motion under play"
            assert changed_pixels(start, end) > 100, f"lecture view {k}: the replay did not reach the run's end"
        assert all(url.startswith("file:") for url in requests), requests
    _timing(f"every order of events in JupyterLab: {time.monotonic() - started:.1f} s")


@pytest.mark.parametrize("app", ["lab", "notebooks"], ids=["jupyterlab", "notebook7"])
def test_a_view_first_shown_by_the_cell_that_runs_a_long_program_moves(lab, app):
    """`%view` and the program in one cell: the kernel is busy the whole time, yet the view
    starts (its widget carries the viewer bundle, its model keeps the scene) and shows the frames."""
    started = time.monotonic()
    cells = ["%arm two_link_planar\n%speed 0.25\n%view\n" + PROGRAM]  # a 12 s run
    name = f"busy-{app}.ipynb"
    (lab.root / name).write_text(notebook_json(cells, "jointlang", "jointlang"))
    with chromium_page(lab.chromium) as page:
        page.goto(lab.url(f"{app}/{'tree/' if app == 'lab' else ''}{name}") + ("&reset" if app == "lab" else ""))
        _wait_for_idle(page)
        _start_cell(page, 0)
        page.wait_for_function(
            "document.querySelector('.jointlang-arm-view canvas')"
            " && !document.querySelector('.jointlang-arm-view-status')",
            timeout=60_000,
        )
        # the cell has no execution count until its reply: the view started while it ran
        running = page.evaluate(
            "window.jupyterapp.shell.currentWidget.content.widgets[0].model.executionCount === null")
        _assert_moving(page, f"6-{app}-busy-cell-during-run")
        _wait_for_cell(page, 0)
        assert running, "the view should have started while the cell was running"
        assert arm_pixels(_view_shot(page)) > 400
    _timing(f"view shown by a busy cell ({app}): {time.monotonic() - started:.1f} s")


REOPEN = ["%arm two_link_planar\n%speed 4\n%view", PROGRAM]

STORED_VISIBLE = """() => [...document.querySelectorAll('.jointlang-stored-view img')].map(img => ({
    visible: img.checkVisibility(), width: img.getBoundingClientRect().width,
    height: img.getBoundingClientRect().height, natural: img.naturalWidth, complete: img.complete }))"""


def test_a_notebook_saved_in_jupyterlab_and_reopened_shows_the_pictures_of_its_views(lab):
    """Run, save through JupyterLab, shut the kernel down, reload: each view's stored picture shows
    (the notebook is trusted, and no widget view in the stored output hides it) under a caption that
    says how the live view comes back (never "model not found"); while the live view runs, that
    duplicate picture is hidden."""
    started = time.monotonic()
    name = "reopen.ipynb"
    (lab.root / name).write_text(notebook_json(REOPEN, "jointlang", "jointlang"))
    with chromium_page(lab.chromium) as page:
        page.goto(lab.url(f"lab/tree/{name}") + "&reset")
        _wait_for_idle(page)
        _run_cell(page, 0)
        page.wait_for_selector(".jointlang-arm-view canvas", timeout=60_000)
        page.wait_for_function("!document.querySelector('.jointlang-arm-view-status')", timeout=60_000)
        stored = page.locator(".jointlang-stored-view")
        stored.first.wait_for(state="attached", timeout=60_000)
        assert stored.count() == 1 and stored.first.is_hidden(), "the live view shows a duplicate picture"
        _run_cell(page, 1)
        # the run's end replaces the stored view through its display id; still hidden under the live view
        page.wait_for_function(
            "() => { const f = document.querySelector('.jointlang-stored-view figcaption');"
            " return !!f && f.textContent.includes('end of the last run'); }", timeout=60_000)
        assert stored.count() == 1 and stored.first.is_hidden()
        assert page.locator(".jointlang-arm-view canvas").first.is_visible()

        page.evaluate("window.jupyterapp.commands.execute('docmanager:save')")
        page.wait_for_function("!window.jupyterapp.shell.currentWidget.context.model.dirty", timeout=60_000)
        saved = (lab.root / name).read_text(encoding="utf-8")
        assert "end of the last run" in saved and "jointlang-stored-view" in saved
        page.evaluate("window.jupyterapp.shell.currentWidget.sessionContext.shutdown()")
        page.wait_for_function(
            "!window.jupyterapp.shell.currentWidget.sessionContext.session", timeout=60_000)

        page.reload()
        wait_for_kernel(page)  # JupyterLab starts a new kernel, which never had the old widgets
        page.wait_for_function(
            f"() => {{ const s = ({STORED_VISIBLE})();"
            " return s.length === 1 && s[0].complete && s[0].natural > 0 && s[0].visible; }", timeout=60_000)
        (shown,) = page.evaluate(STORED_VISIBLE)
        assert shown["width"] >= 200 and shown["height"] >= 200, shown
        picture = page.locator(".jointlang-stored-view img").first.screenshot()
        _save("13-reopened-stored-picture.png", picture)
        _save("13-reopened-cell.png", page.locator(".jp-Cell").first.screenshot())
        assert arm_pixels(picture) > 100, "the stored picture does not show the arm's links"
        caption = page.inner_text(".jointlang-stored-view figcaption")
        assert "end of the last run (t = 3." in caption, caption
        assert not page.locator(".jointlang-arm-view").count()
        # the dead panel (the widget manager gives up on its model once it has asked the new
        # kernel) says how the live view comes back, never "model not found"
        page.wait_for_selector(".jp-OutputArea-child .jupyter-widgets", state="attached", timeout=60_000)
        assert "model not found" not in page.inner_text(".jp-Notebook")
        captions = page.evaluate(
            "() => [...document.querySelectorAll('.jp-OutputArea-child .jupyter-widgets')]"
            ".map(w => getComputedStyle(w, '::after').content)")
        assert captions and all("run this cell to bring it back" in c for c in captions), captions
    _timing(f"saved, reopened, stored picture shown in JupyterLab: {time.monotonic() - started:.1f} s")
