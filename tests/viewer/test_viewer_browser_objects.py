"""The table's objects in Debian's Chromium: JupyterLab, the jointlang kernel, the pick-and-place SCARA.

One JupyterLab for all of it.  ``%scene`` puts a green box and an obstacle on the table: their
pixels appear on the canvas.  The arm grips the box and carries it during a paced run: screenshots
taken while the run goes on show the box's pixels moving.  ``%camera`` puts the camera's picture in
a pane beside the canvas (its stored copy under the cell is hidden while the pane shows it); the
pane retakes it when the run ends, and its refresh button takes a fresh one after a move; saved and
reopened without the kernel, the notebook shows the stored camera picture under its cell.  Then the run's ``%export html`` page, opened offline from
``file://``, draws the box and the obstacle and carries the box when scrubbed.  Screenshots are kept
under ``artifacts/viewer/objects-*.png``.  In CI (CI=true) a missing Chromium fails the test.
"""

from __future__ import annotations

import time

import numpy as np
import pytest

from lab_harness import chromium_page, jupyterlab, notebook_json, png_pixels, wait_for_kernel
from test_viewer_browser import (_chromium, _open_and_show_the_view, _open_offline, _run_cell, _save, _start_cell,
                                 _timing, _wait_for_cell)

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

SCENE = """
[[objects]]
shape = "box"
x = 0.0
y = 45.0
w = 16.0
l = 16.0
h = 6.0
yaw = 0.0
color = "green"

[[obstacles]]
x = -30.0
y = -20.0
w = 12.0
l = 6.0
h = 10.0
"""

CELLS = [
    "%arm scara_gripper\n%view",
    "%scene pick.toml",
    "%camera",
    # over the box, down onto its top (6 cm high: the hand at z = 25 - 19), grip; the box is wider than
    # the joints' drums, so that it shows around them
    "%speed max\nSetJointAngle(1, 90);\nSetJointAngle(3, 19);\nGrip(1);",
    # carry it: 10 cm up while the shoulder turns back 60 degrees, in 3 s shown at half speed
    "%speed 0.5\nPushJointPoly(3, [0; -6.6667; 2.2222], 3);\nPushJointPoly(1, [0; -40; 13.3333], 3);\nStartTimer();",
    "SetJointAngle(1, 60);",
    "%export html pick.html",
]


def green_pixels(px: np.ndarray) -> np.ndarray:
    """Where a screenshot shows the green box (lit or in shade): a mask."""
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    return (g > 70) & (g > r + 35) & (g > b + 25)


def neutral_dark_pixels(px: np.ndarray) -> int:
    """Pixels of the dark gray obstacle (the background is a blue gradient, the table light)."""
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    return int(np.count_nonzero((np.maximum(np.maximum(r, g), b) - np.minimum(np.minimum(r, g), b) < 14)
                                & (r > 30) & (r < 120)))


def green_centre(png: bytes) -> np.ndarray:
    mask = green_pixels(png_pixels(png))
    assert mask.sum() > 80, "the green box is not on the canvas"
    rows, cols = np.nonzero(mask)
    return np.array([cols.mean(), rows.mean()])


def _canvas_shot(page) -> bytes:
    page.wait_for_timeout(1000)  # let meshcat render the last commands
    return page.locator(".jointlang-arm-view-box").first.screenshot()


def _carried_shots(page, gap_ms: int = 500) -> list[bytes]:
    """Screenshots of the canvas while the panel says the run is going on."""
    running = page.locator(".jointlang-view-panel").first.filter(has_text="(running)")
    running.wait_for(timeout=60_000)
    shots = []
    while True:
        page.wait_for_timeout(gap_ms)
        shot = page.locator(".jointlang-arm-view-box").first.screenshot()
        if not running.count():
            return shots
        shots.append(shot)


PANE = """() => {
    const img = document.querySelector('.jointlang-camera-pane.jointlang-camera-shown img');
    const box = document.querySelector('.jointlang-arm-view-box').getBoundingClientRect();
    if (!img || !img.complete || !img.naturalWidth) return null;
    const r = img.getBoundingClientRect();
    return {left: r.left, top: r.top, width: r.width, height: r.height, natural: [img.naturalWidth, img.naturalHeight],
            src: img.src, caption: img.closest('figure').querySelector('figcaption').textContent,
            boxRight: box.right, boxTop: box.top, boxBottom: box.bottom};
}"""


def test_objects_are_drawn_carried_and_seen_by_the_camera_beside_the_view(tmp_path):
    started = time.monotonic()
    chromium = _chromium()
    with jupyterlab() as lab, chromium_page(chromium) as page:
        (lab.root / "pick.toml").write_text(SCENE)
        (lab.root / "objects.ipynb").write_text(notebook_json(CELLS, "jointlang", "jointlang"))
        # the empty table, then the scene: the box and the obstacle appear on the canvas
        errors = _open_and_show_the_view(page, lab.url("lab/tree/objects.ipynb"))
        empty = _canvas_shot(page)
        _run_cell(page, 1)
        placed = _canvas_shot(page)
        _save("objects-1-empty.png", empty)
        _save("objects-2-scene.png", placed)
        assert green_pixels(png_pixels(empty)).sum() == 0
        assert green_pixels(png_pixels(placed)).sum() > 150, "the box is not drawn"
        dark_before, dark_after = neutral_dark_pixels(png_pixels(empty)), neutral_dark_pixels(png_pixels(placed))
        assert dark_after > dark_before + 150, f"the obstacle is not drawn ({dark_before} -> {dark_after} pixels)"

        # %camera: the picture in a pane beside the canvas, its stored copy under the cell hidden
        assert not page.locator(".jointlang-camera-pane.jointlang-camera-shown").count()
        _run_cell(page, 2)
        page.wait_for_function(f"({PANE})() !== null", timeout=30_000)
        pane = page.evaluate(PANE)
        assert pane["natural"] == [320, 240]
        assert pane["width"] >= 150 and abs(pane["height"] / pane["width"] - 0.75) < 0.02, pane
        assert pane["left"] >= pane["boxRight"] - 1, f"the camera pane is not beside the canvas: {pane}"
        assert pane["top"] < pane["boxBottom"] and pane["top"] >= pane["boxTop"] - 40, pane
        assert pane["caption"] == "camera at t = 0 s (320 \u00d7 240 px)"
        picture = page.locator(".jointlang-camera-pane img").first.screenshot()
        _save("objects-3-camera-pane.png", picture)
        _save("objects-3-panel.png", page.locator(".jointlang-view-panel").first.screenshot())
        seen = png_pixels(picture)
        colours, counts = np.unique(seen.reshape(-1, 3), axis=0, return_counts=True)
        assert counts.sum() - counts.max() > 500, "the camera picture is blank"  # the table, the arm, the things
        assert green_pixels(seen).sum() > 100, "the camera does not see the green box"
        stored = page.locator(".jointlang-stored-camera")
        assert stored.count() == 1 and stored.locator("img").first.is_hidden()
        assert "shown beside the 3D view" in page.evaluate(
            "getComputedStyle(document.querySelector('.jointlang-stored-camera figcaption'), '::after').content")

        # grip, then carry the box during a paced run: it moves between frames
        _run_cell(page, 3)
        gripped = _canvas_shot(page)
        _save("objects-4-gripped.png", gripped)
        _start_cell(page, 4)
        shots = _carried_shots(page)
        _wait_for_cell(page, 4)
        carried = _canvas_shot(page)
        _save("objects-5-carried.png", carried)
        assert len(shots) >= 3, f"the run ended before three frames were seen ({len(shots)})"
        _save("objects-5-during-carry.png", shots[len(shots) // 2])
        centres = [green_centre(shot) for shot in [gripped, *shots, carried]]
        steps = [float(np.linalg.norm(b - a)) for a, b in zip(centres, centres[1:])]
        assert sum(step > 2.0 for step in steps) >= 3, f"the held box did not move between frames: {steps}"
        assert np.linalg.norm(centres[-1] - centres[0]) > 30, centres

        # the pane retook its picture when the run ended: the arm and the box where they are now
        page.wait_for_function(f"() => {{ const p = ({PANE})(); return p && p.caption.startsWith('camera at t = 3'); }}",
                               timeout=30_000)
        retaken = png_pixels(page.locator(".jointlang-camera-pane img").first.screenshot())
        assert np.count_nonzero(np.abs(retaken - seen).max(axis=-1) > 48) > 300

        # a move outside a run leaves the picture as it is, until the refresh button takes a fresh one
        _run_cell(page, 5)
        before = page.evaluate(PANE)
        page.locator(".jointlang-camera-refresh").first.click()
        page.wait_for_function(f"(src) => {{ const p = ({PANE})(); return p && p.src !== src; }}",
                               arg=before["src"], timeout=30_000)
        refreshed = png_pixels(page.locator(".jointlang-camera-pane img").first.screenshot())
        assert np.count_nonzero(np.abs(refreshed - retaken).max(axis=-1) > 48) > 100

        # the run's replay page, offline: the box and the obstacle drawn, the box carried by the scrubber
        _run_cell(page, 6)
        exported = lab.root / "pick.html"
        assert exported.is_file()
        assert not errors, f"page errors: {errors}"

        # saved, the kernel shut down, reopened: the stored camera picture shows under its cell
        page.evaluate("window.jupyterapp.commands.execute('docmanager:save')")
        page.wait_for_function("!window.jupyterapp.shell.currentWidget.context.model.dirty", timeout=60_000)
        page.evaluate("window.jupyterapp.shell.currentWidget.sessionContext.shutdown()")
        page.wait_for_function("!window.jupyterapp.shell.currentWidget.sessionContext.session", timeout=60_000)
        page.reload()
        wait_for_kernel(page)
        page.wait_for_function(
            "() => { const img = document.querySelector('.jointlang-stored-camera img');"
            " return !!img && img.complete && img.naturalWidth > 0 && img.checkVisibility(); }", timeout=60_000)
        reopened = page.locator(".jointlang-stored-camera img").first
        _save("objects-7-reopened-camera.png", reopened.screenshot())
        assert reopened.bounding_box()["width"] >= 200
        assert green_pixels(png_pixels(reopened.screenshot())).sum() > 100
        assert page.inner_text(".jointlang-stored-camera figcaption") == "camera at t = 0 s (320 \u00d7 240 px)"
        offline, requests = _open_offline(page, exported)
        start = offline.locator(".jointlang-replay-box").screenshot()
        offline.evaluate("() => { const s = document.querySelector('.jointlang-scrub'); s.value = s.max;"
                         " s.dispatchEvent(new Event('input')); }")
        offline.wait_for_timeout(800)
        end = offline.locator(".jointlang-replay-box").screenshot()
        _save("objects-6-export-start.png", start)
        _save("objects-6-export-end.png", end)
        assert neutral_dark_pixels(png_pixels(start)) > 150, "the exported page lacks the obstacle"
        assert np.linalg.norm(green_centre(end) - green_centre(start)) > 30, "the export does not carry the box"
        assert all(url.startswith("file:") for url in requests), requests
        offline.close()
    _timing(f"objects drawn, carried, seen by the camera and exported in JupyterLab: {time.monotonic() - started:.1f} s")
