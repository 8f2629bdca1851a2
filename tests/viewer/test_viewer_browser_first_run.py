"""The first run on a fresh page is shown whole, in real JupyterLab with Debian's Chromium.

Run All of ``%view`` and a 3 s paced run (real time) on a fresh page and kernel, with the page's
first load of the viewer slowed down (Chromium's CPU throttling, ``Emulation.setCPUThrottlingRate``,
lifted once the canvas exists): the ``%view`` cell ends once its view draws, and the kernel holds
the run before t = 0 until the view draws, so the canvas shows the run frame by frame -- at least 12 distinct poses of the arm painted during
it -- instead of the folded arm, a frozen page and a jump to the end.  The printed figures (time
from the cell's start to the first painted pose, poses painted) go to stdout.
"""

from __future__ import annotations

import pytest

from lab_harness import chromium_page, jupyterlab, notebook_json
from test_viewer_browser import PROGRAM, _chromium, _run_all, _wait_for_cell
from lab_harness import wait_for_kernel

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

THROTTLE = 6  # the page's CPU six times slower while it first loads the viewer

# Every animation frame: the pose of frame2 (the elbow's frame) as meshcat holds it, kept when it
# changed, with the time; and the time each cell's execution started (the kernel's execute_input).
SAMPLER = """() => {
    window.jointlangPoses = [];
    window.jointlangCellStarts = {};
    const kernel = window.jupyterapp.shell.currentWidget.sessionContext.session.kernel;
    kernel.iopubMessage.connect((_, msg) => {
        if (msg.header.msg_type === 'execute_input')
            window.jointlangCellStarts[msg.content.execution_count] = performance.now();
    });
    let last = '';
    const sample = () => {
        const view = document.querySelector('.jointlang-arm-view');
        const viewer = view && view.jointlangViewer;
        if (viewer) {
            const o = viewer.scene_tree.find(['meshcat', 'jointlang', 'frame2']).object;
            const key = [...o.position.toArray(), ...o.quaternion.toArray()].map(x => x.toFixed(4)).join();
            if (key !== last) { last = key; window.jointlangPoses.push([performance.now(), key]); }
        }
        requestAnimationFrame(sample);
    };
    requestAnimationFrame(sample);
}"""


def test_the_first_paced_run_on_a_fresh_slowed_page_is_shown_frame_by_frame():
    with jupyterlab() as lab, chromium_page(_chromium()) as page:
        (lab.root / "first.ipynb").write_text(notebook_json(["%arm two_link_planar\n%view", PROGRAM],
                                                            "jointlang", "jointlang"))
        cdp = page.context.new_cdp_session(page)
        page.goto(lab.url("lab/tree/first.ipynb"))
        wait_for_kernel(page)
        page.wait_for_function("window.jupyterapp.shell.currentWidget.sessionContext.session.kernel"
                               ".status === 'idle'", timeout=90_000)
        page.evaluate(SAMPLER)
        cdp.send("Emulation.setCPUThrottlingRate", {"rate": THROTTLE})
        _run_all(page)
        page.wait_for_function("!!document.querySelector('.jointlang-arm-view canvas')", timeout=90_000)
        cdp.send("Emulation.setCPUThrottlingRate", {"rate": 1})
        _wait_for_cell(page, 1)
        poses = page.evaluate("window.jointlangPoses")
        starts = page.evaluate("window.jointlangCellStarts")
        run_start = starts["2"]
        first = poses[0][0] - run_start
        during = [p for p in poses if p[0] >= run_start]
        print(f"first painted pose {first / 1000:.2f} s after the run's cell started; "
              f"{len(during)} distinct poses painted during the run")
        assert len(during) >= 12, poses
        assert first <= 800, f"the first pose was painted {first:.0f} ms after the cell started"
