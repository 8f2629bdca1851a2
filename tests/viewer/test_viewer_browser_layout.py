"""The %view panel fits a small window, in real JupyterLab with Debian's Chromium: at 800x600 with
the file browser open the controls wrap under the canvas, each slider's label goes above its track, which keeps 230 px or more, and its
value column, Home and Reset are inside the panel; with the camera pane shown the canvas keeps at
least 420 px (or the whole width); a panel that is no longer live says so in its caption."""

from __future__ import annotations

import pytest

from lab_harness import chromium_page, jupyterlab, notebook_json
from test_viewer_browser import _chromium, _run_cell
from lab_harness import wait_for_kernel

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

CELLS = ["%arm two_link_planar\n%view", "%camera", "%view", "%view", "%view"]

BOXES = """() => {
    const panel = document.querySelector('.jointlang-view-panel');
    const box = (e) => { const r = e.getBoundingClientRect();
                         return {left: r.left, right: r.right, top: r.top, bottom: r.bottom, width: r.width}; };
    const q = (s) => [...panel.querySelectorAll(s)].map(box);
    return {panel: box(panel), canvas: box(panel.querySelector('.jointlang-arm-view-box')),
            controls: box(panel.querySelector('.jointlang-view-controls')),
            tracks: q('.jointlang-joint-input'), values: q('.jointlang-joint-value'),
            buttons: q('button.jointlang-control-button'), camera: q('.jointlang-camera-pane.jointlang-camera-shown')};
}"""


def test_the_panel_wraps_and_keeps_its_controls_whole_in_a_small_window():
    with jupyterlab() as lab, chromium_page(_chromium(), width=800, height=600) as page:
        (lab.root / "small.ipynb").write_text(notebook_json(CELLS, "jointlang", "jointlang"))
        page.goto(lab.url("lab/tree/small.ipynb"))
        wait_for_kernel(page)
        page.evaluate("() => window.jupyterapp.shell.activateById('filebrowser')")
        page.wait_for_selector("#filebrowser", state="visible", timeout=30_000)
        _run_cell(page, 0)
        page.wait_for_selector(".jointlang-view-panel .jointlang-arm-view canvas", timeout=60_000)
        page.wait_for_timeout(800)
        b = page.evaluate(BOXES)
        assert b["panel"]["width"] < 900, b["panel"]
        assert b["controls"]["top"] >= b["canvas"]["bottom"] - 1, b  # wrapped under the canvas
        assert all(t["width"] >= 230 for t in b["tracks"]), (b["tracks"], b["panel"], b["controls"])
        assert len([x for x in b["buttons"] if x["width"]]) >= 2  # Home and Reset at least
        for item in [x for x in b["values"] + b["buttons"] if x["width"]]:  # those on screen
            assert b["panel"]["left"] - 1 <= item["left"] and item["right"] <= b["panel"]["right"] + 1, (item, b)

        _run_cell(page, 1)
        page.wait_for_selector(".jointlang-view-panel .jointlang-camera-shown", timeout=60_000)
        page.wait_for_timeout(800)
        b = page.evaluate(BOXES)
        assert b["camera"], b
        assert b["canvas"]["width"] >= min(420, b["panel"]["width"] - 2), (b["canvas"], b["panel"])

        for i in (2, 3, 4):
            _run_cell(page, i)
        page.wait_for_function("document.querySelectorAll('.jointlang-view-panel').length === 4", timeout=60_000)
        captions = page.evaluate("() => [...document.querySelectorAll('.jointlang-view-panel')]"
                                 ".map(p => p.textContent.includes('no longer live: only the 3 newest'))")
        assert captions == [True, False, False, False], captions
