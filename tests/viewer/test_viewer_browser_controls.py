"""The view's controls in Debian's Chromium: the joint sliders follow a paced run in JupyterLab and
end at its final pose without pulling the arm back; the exported replay page's clock, played to the
end offline from file://, ends at the run's end time (3.00 s for a 3.00 s run, 2.20 s for a 2.20 s one)."""

from __future__ import annotations

import pytest

from lab_harness import chromium_page, jupyterlab, notebook_json, wait_for_kernel
from test_viewer_browser import CHECK, PROGRAM, _chromium, _expected_pose_text, _run_cell

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

RECORD_SLIDERS = """() => {
    window.jointlangSliders = [];
    const read = () => [...document.querySelectorAll('.jointlang-joint-slider .jointlang-joint-value')]
        .map(e => e.textContent);
    const tick = () => {
        const now = read(), seen = window.jointlangSliders;
        if (!seen.length || seen[seen.length - 1].join() !== now.join()) seen.push(now);
        if (!window.jointlangSlidersDone) setTimeout(tick, 40);
    };
    tick();
}"""


def test_sliders_follow_a_paced_run_and_end_at_its_final_pose():
    chromium = _chromium()
    with jupyterlab() as lab, chromium_page(chromium) as page:
        cells = ["%arm two_link_planar\n%speed 1\n%view", PROGRAM, CHECK]
        (lab.root / "sliders.ipynb").write_text(notebook_json(cells, "jointlang", "jointlang"))
        page.goto(lab.url("lab/tree/sliders.ipynb"))
        wait_for_kernel(page)
        _run_cell(page, 0)
        page.wait_for_selector(".jointlang-joint-slider .jointlang-joint-value", timeout=60_000)
        page.evaluate(RECORD_SLIDERS)
        _run_cell(page, 1)
        page.wait_for_timeout(1500)  # the browser's late messages reach the kernel after the run
        page.evaluate("() => { window.jointlangSlidersDone = true; }")
        seen = [[float(v) for v in values] for values in page.evaluate("window.jointlangSliders")]
        final = [float(v) for v in _expected_pose_text().split("=")[1].split()]
        # the sliders show the kernel's pose itself (to their 0.1 readout), not a step it was rounded to
        assert seen[0] == [0.0, 180.0] and seen[-1] == pytest.approx([round(v, 1) for v in final], abs=1e-9)
        between = [values for values in seen if 5.0 < values[0] < 85.0]
        assert len(between) >= 5, f"the sliders did not follow the run: {seen}"
        assert all(a[0] <= b[0] for a, b in zip(seen, seen[1:])), seen  # never pulled back
        _run_cell(page, 2)
        page.wait_for_function(
            "(text) => [...document.querySelectorAll('.jp-OutputArea-output')].some(o => o.innerText.includes(text))",
            arg=_expected_pose_text(), timeout=30_000)


SHORT = "matrix c = [0; -40; 13.3333];\nPushJointPoly(1, c, 2);\nStartTimer();"  # held back: ends at 2.20 s


@pytest.mark.parametrize("program, end", [(PROGRAM, "3.00"), (SHORT, "2.20")], ids=["3.00s", "2.20s"])
def test_the_replay_clock_ends_at_the_run_end_time(tmp_path, program, end):
    from jointlang_kernel.session import Session
    from jointlang_kernel.viewer import export_html

    session = Session("two_link_planar", write=lambda text: None, workdir=tmp_path)
    session.execute(program, cell=True)
    duration = session.robot.recording.duration - float(session.robot.recording.t[0])
    assert f"{duration:.2f}" == end
    page_path = export_html(session, "replay.html")
    with chromium_page(_chromium()) as page:
        page.context.set_offline(True)
        page.goto(page_path.as_uri())
        page.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)
        for _ in range(2):  # played to the end, then again from the start
            page.click(".jointlang-play")
            page.wait_for_function("document.querySelector('.jointlang-play').textContent === 'Play'"
                                   " && document.querySelector('.jointlang-time').textContent !== 't = 0.00 s'",
                                   timeout=60_000)
            assert page.inner_text(".jointlang-time") == f"t = {end} s"
            assert float(page.eval_on_selector(".jointlang-scrub", "s => s.value")) == pytest.approx(duration)
