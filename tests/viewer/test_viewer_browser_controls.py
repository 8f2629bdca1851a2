"""The view's controls in Debian's Chromium: the joint sliders follow a paced run in JupyterLab and
end at its final pose without pulling the arm back; the exported replay page's clock, played to the
end offline from file://, ends at the run's end time (3.00 s for a 3.00 s run, 2.20 s for a 2.20 s one);
a click on Home, trace, the speed menu and the replay's scrubber and play button (scrubbed during play too)
reaches the kernel, and a
menu choice the kernel does not offer is refused in the panel."""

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


ANGLES = 'printf("%.3f %.3f\\n", GetJointAngle(1), GetJointAngle(2));'
CONTROLS = ["%arm two_link_planar\n%speed max\n%view", "%pose 40 90", ANGLES, "%speed", PROGRAM, "%trace off", CHECK]


def _printed(page, index: int) -> str:
    return page.evaluate("(i) => window.jupyterapp.shell.currentWidget.content.widgets[i].node"
                         ".querySelector('.jp-OutputArea-output').innerText", index).strip()


def test_a_click_on_home_trace_speed_and_replay_reaches_the_kernel_and_a_refused_one_is_said():
    with jupyterlab() as lab, chromium_page(_chromium()) as page:
        (lab.root / "controls.ipynb").write_text(notebook_json(CONTROLS, "jointlang", "jointlang"))
        errors: list[str] = []
        page.on("pageerror", lambda exc: errors.append(str(exc)))
        page.goto(lab.url("lab/tree/controls.ipynb"))
        wait_for_kernel(page)
        _run_cell(page, 0)
        page.wait_for_selector(".jointlang-view-controls .jointlang-control-home", timeout=60_000)
        _run_cell(page, 1)
        _run_cell(page, 2)
        assert _printed(page, 2) == "40.000 90.000"

        # Home: the kernel moves the arm, the sliders show it
        page.click(".jointlang-control-home")
        page.wait_for_function("() => [...document.querySelectorAll('.jointlang-joint-value')]"
                               ".map(e => e.textContent).join() === '0.0,180.0'", timeout=30_000)
        _run_cell(page, 2)
        assert _printed(page, 2) == "0.000 180.000"

        # trace: the box shows the kernel's value, so it is ticked once the kernel took the click
        page.click(".jointlang-control-trace")
        page.wait_for_function("() => document.querySelector('.jointlang-control-trace').checked", timeout=30_000)
        _run_cell(page, 5)  # %trace off, from the kernel's side: the box follows
        page.wait_for_function("() => !document.querySelector('.jointlang-control-trace').checked", timeout=30_000)

        # speed: the menu's choice is the kernel's %speed
        page.select_option(".jointlang-control-speed", "2x")
        page.wait_for_function("() => document.querySelector('.jointlang-control-speed').value === '2x'",
                               timeout=30_000)
        _run_cell(page, 3)
        assert _printed(page, 3) == "speed: 2x"

        # replay: a scrub and the play button's frames reach the kernel, which answers with the clock
        _run_cell(page, 4)
        page.wait_for_function("() => document.querySelector('.jointlang-replay-label').textContent"
                               " === 'replay: t = 3.00 s of 3.00 s'", timeout=30_000)
        page.eval_on_selector(".jointlang-control-scrub",
                              "s => { s.value = '0'; s.dispatchEvent(new Event('input', {bubbles: true})); }")
        page.wait_for_function("() => document.querySelector('.jointlang-replay-label').textContent"
                               " === 'replay: t = 0.00 s of 3.00 s'", timeout=30_000)
        page.click(".jointlang-control-play")
        clocks = page.evaluate("""() => new Promise((done) => {
            const label = document.querySelector('.jointlang-replay-label'), seen = [label.textContent];
            new MutationObserver(() => {
                seen.push(label.textContent);
                if (label.textContent === 'replay: t = 3.00 s of 3.00 s') done(seen);
            }).observe(label, {childList: true, characterData: true, subtree: true});
        })""")
        assert len(clocks) >= 10 and clocks[-1] == "replay: t = 3.00 s of 3.00 s", clocks
        page.wait_for_function("() => document.querySelector('.jointlang-control-play').textContent === 'Play'",
                               timeout=30_000)
        # played again from the start, scrubbed back to 0 half-way: the play goes on from there to the end
        page.click(".jointlang-control-play")
        times = page.evaluate("""() => new Promise((done) => {
            const label = document.querySelector('.jointlang-replay-label'), seen = [];
            const scrub = document.querySelector('.jointlang-control-scrub');
            let scrubbed = false;
            new MutationObserver(() => {
                const t = Number(label.textContent.split(' ')[3]);
                seen.push(t);
                if (!scrubbed && t >= 1.5) {
                    scrubbed = true;
                    scrub.value = '0';
                    scrub.dispatchEvent(new Event('input', {bubbles: true}));
                }
                if (scrubbed && t === 3) done(seen);
            }).observe(label, {childList: true, characterData: true, subtree: true});
        })""")
        back = next(i for i, (a, b) in enumerate(zip(times, times[1:])) if b < a) + 1
        assert times[back] == 0.0 and times[back - 1] >= 1.5, times
        assert all(a <= b for a, b in zip(times[back:], times[back + 1:])) and times[-1] == 3.0, times
        page.wait_for_function("() => document.querySelector('.jointlang-control-play').textContent === 'Play'",
                               timeout=30_000)
        _run_cell(page, 6)  # the replay never moved the robot
        assert _printed(page, 6) == _expected_pose_text()

        # a choice the kernel does not offer (a page that was tampered with) is refused in the panel
        page.eval_on_selector(".jointlang-control-speed", """s => {
            const o = document.createElement('option'); o.value = o.textContent = '11x'; s.appendChild(o);
            s.value = '11x'; s.dispatchEvent(new Event('change', {bubbles: true})); }""")
        page.wait_for_function("() => document.querySelector('.jointlang-panel-status').innerText"
                               ".includes('the speed from the browser is not one of 0.25x')", timeout=30_000)
        assert page.eval_on_selector(".jointlang-control-speed", "s => s.value") == "2x"
        _run_cell(page, 3)
        assert _printed(page, 3) == "speed: 2x"
        assert not errors, errors
