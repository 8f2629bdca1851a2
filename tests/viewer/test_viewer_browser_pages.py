"""Lecture pages, slides and the course site in Debian's Chromium, opened from ``file://`` with the
network cut and every request to anything but a file refused and recorded: the math is typeset,
every view replays, the scrubber works during play, and an arm named as markup stays text.

The notebooks are made of the outputs a ``%view`` writes (``publish.stored_view_bundle`` of a real
robot after a real run), so no kernel is needed here; the kernel-written notebook is covered by
test_viewer_export.py."""

from __future__ import annotations

import nbformat
import numpy as np
import pytest

from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.viewer import export_html
from jointlang_kernel.viewer.publish import WIDGET_VIEW_MIME, panel_caption, stored_view_bundle
from lab_harness import REPO, chromium_page
from test_viewer_browser import _chromium
from viewer_helpers import move, session_for

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

EVIL = "<img src=x onerror=window.__pwned=1>"
MATH = r"The cubic $\Theta(t) = c_0 + c_1 t + c_2 t^2 + c_3 t^3$ is fixed by $$A c = b.$$"


def _evil_arm(tmp_path) -> str:
    text = (REPO / "arms" / "two_link_planar.toml").read_text(encoding="utf-8")
    text = text.replace('name = "two_link_planar"', f'name = "{EVIL}"', 1)
    text = text.replace('name = "shoulder"', f'name = "{EVIL}"', 1)
    path = tmp_path / "evil.toml"
    path.write_text(text, encoding="utf-8")
    return str(path)


def _ran(arm="two_link_planar", target=(90.0, -60.0), seconds=4.0) -> Robot:
    robot = Robot(arm)
    robot.set_trace(True)
    move(robot, list(target), seconds)
    return robot


def _view_cell(robot):
    """A ``%view`` cell as the kernel saves it: the live panel's output, then the stored view."""
    panel = type("Panel", (), {"robot": robot})()
    return nbformat.v4.new_code_cell("%view", outputs=[
        nbformat.v4.new_output("display_data", data={
            WIDGET_VIEW_MIME: {"model_id": "0" * 32, "version_major": 2, "version_minor": 0},
            "text/plain": panel_caption(panel)}),
        nbformat.v4.new_output("display_data", data=stored_view_bundle(robot)),
    ])


def _notebook(*cells):
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}
    nb.cells = list(cells)
    return nb


def _export(nb, exporter, path):
    from jointlang_kernel.viewer import lecture

    body, _ = getattr(lecture, exporter)().from_notebook_node(nb, resources={"metadata": {"name": path.stem}})
    path.write_text(body, encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def browser():
    with chromium_page(_chromium()) as page:
        yield page


@pytest.fixture
def offline(browser):
    """A new tab with the network cut; (tab, the URLs it asked for that are not files or inline data)."""
    context = browser.context
    context.set_offline(True)
    tab = context.new_page()
    asked: list[str] = []
    tab.route(lambda url: not url.startswith("file:"), lambda route: route.abort())
    tab.on("request", lambda req: None if req.url.startswith(("file:", "data:")) else asked.append(req.url))
    errors: list[str] = []
    tab.on("pageerror", lambda err: errors.append(str(err)))
    tab.jointlang_errors = errors
    yield tab, asked
    tab.close()


def _open(tab, path):
    tab.goto(path.as_uri())
    tab.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)


def test_a_lecture_page_opened_offline_typesets_its_math_and_replays_its_view(offline, tmp_path):
    tab, asked = offline
    page = _export(_notebook(nbformat.v4.new_markdown_cell(MATH), _view_cell(_ran())), "ReplayHTMLExporter",
                   tmp_path / "lecture.replay.html")
    _open(tab, page)
    tab.wait_for_function("document.body.dataset.jointlangMath !== undefined")
    math = tab.evaluate("""() => ({
        inline: document.querySelectorAll('.jp-RenderedMarkdown .katex:not(.katex-display .katex)').length,
        display: document.querySelectorAll('.jp-RenderedMarkdown .katex-display').length,
        raw: [...document.querySelectorAll('.jp-RenderedMarkdown')].map(e => e.innerText).join(' ')
             .includes('$'),
        font: document.fonts.check('16px KaTeX_Main'),
        players: [...document.querySelectorAll('.jointlang-replay')].map(r => r.dataset.jointlangReady),
        text: document.body.innerText })""")
    assert math["inline"] == 1 and math["display"] == 1 and not math["raw"], math
    assert math["font"], "KaTeX's font is not loaded from the page"
    assert math["players"] == ["1"]
    assert "run the cell" not in math["text"] and "3D view of the arm" not in math["text"]
    assert asked == [] and tab.jointlang_errors == []


def _frame1_angle(tab) -> float:
    """Joint 1 of the replay's arm, read from the 3D scene (frame 1 is Rz(q1) for the planar arm)."""
    q = tab.evaluate("""() => {
        const viewer = document.querySelector('.jointlang-replay').jointlangViewer;
        const o = viewer.scene_tree.find(['meshcat', 'jointlang', 'frame1']).object.quaternion;
        return [o.z, o.w]; }""")
    return float(np.degrees(2 * np.arctan2(q[0], q[1])))


def _clock(tab) -> float:
    return float(tab.inner_text(".jointlang-time").split("=")[1].split("s")[0])


def test_play_then_a_click_mid_bar_puts_the_arm_and_the_clock_at_the_same_time(offline, tmp_path):
    tab, asked = offline
    robot = _ran(target=(90.0, -60.0), seconds=12.0)
    rec = robot.recording
    duration = float(rec.t[-1] - rec.t[0])
    page = export_html(session_for(robot, tmp_path), "scrub.html")
    _open(tab, page)
    tab.click(".jointlang-play")
    tab.wait_for_function("parseFloat(document.querySelector('.jointlang-time').textContent.slice(4)) > 0.3")
    bar = tab.locator(".jointlang-scrub").bounding_box()
    tab.mouse.click(bar["x"] + 0.5 * bar["width"], bar["y"] + 0.5 * bar["height"])
    clicked = float(tab.eval_on_selector(".jointlang-scrub", "s => s.value"))
    assert 0.35 * duration < clicked < 0.65 * duration
    # it plays on from the click: the clock passes the clicked time, far from the run's end
    tab.wait_for_function("parseFloat(document.querySelector('.jointlang-time').textContent.slice(4))"
                          f" > {clicked + 0.3}")
    assert tab.inner_text(".jointlang-play") == "Pause"
    tab.click(".jointlang-play")
    t = _clock(tab)
    assert clicked < t < duration - 1.0
    # the bar moves in steps of one tick
    assert float(tab.eval_on_selector(".jointlang-scrub", "s => s.value")) == pytest.approx(t, abs=0.05 + 1e-9)
    expected = float(np.interp(t, rec.t - rec.t[0], rec.pos[:, 0]))
    assert _frame1_angle(tab) == pytest.approx(expected, abs=0.5), (t, expected)
    assert asked == [] and tab.jointlang_errors == []


@pytest.mark.parametrize("kind", ["export", "jointlang_html", "jointlang_slides"])
def test_an_arm_named_as_markup_shows_its_name_and_runs_no_script(offline, tmp_path, kind):
    tab, asked = offline
    robot = _ran(arm=_evil_arm(tmp_path))
    if kind == "export":
        page = export_html(session_for(robot, tmp_path), "evil.html")
    else:
        from jointlang_kernel.viewer.publish import dh_table_html

        dh = nbformat.v4.new_code_cell("%dh", outputs=[nbformat.v4.new_output(
            "display_data", data={"text/html": dh_table_html(robot.arm), "text/plain": "DH"})])
        exporter = "ReplayHTMLExporter" if kind == "jointlang_html" else "ReplaySlidesExporter"
        page = _export(_notebook(nbformat.v4.new_markdown_cell("# Evil"), _view_cell(robot), dh), exporter,
                       tmp_path / f"evil.{kind}.html")
    _open(tab, page)
    seen = tab.evaluate("""() => ({
        pwned: window.__pwned, broken: document.querySelectorAll('img[src="x"]').length,
        caption: document.querySelector('.jointlang-caption').textContent, text: document.body.textContent })""")
    assert seen["pwned"] is None and seen["broken"] == 0
    assert seen["caption"].startswith(EVIL)
    if kind != "export":
        assert seen["text"].count(EVIL) >= 3   # the caption, the DH table's title and its joint name
    assert asked == [] and tab.jointlang_errors == []


def test_slides_replay_every_view_with_math_and_nothing_fetched(offline, tmp_path):
    tab, asked = offline
    nb = _notebook(nbformat.v4.new_markdown_cell("# Two runs\n\n" + MATH), _view_cell(_ran()),
                   nbformat.v4.new_markdown_cell("## The pen arm"),
                   _view_cell(_ran("pen_arm", target=(60.0, 60.0, 10.0), seconds=2.0)))
    page = _export(nb, "ReplaySlidesExporter", tmp_path / "talk.slides.html")
    _open(tab, page)
    tab.wait_for_function("window.Reveal && Reveal.isReady()")
    assert tab.evaluate("Reveal.getTotalSlides()") == 2
    assert tab.evaluate("document.querySelectorAll('.reveal .katex').length") == 2
    for index in range(2):
        tab.evaluate(f"Reveal.slide({index})")
        player = tab.locator(".reveal section.present .jointlang-replay")
        assert player.count() == 1 and player.get_attribute("data-jointlang-ready") == "1"
        player.locator(".jointlang-play").click()
        tab.wait_for_function("parseFloat(document.querySelector('.reveal section.present .jointlang-time')"
                              ".textContent.slice(4)) > 0.2")
        box = player.locator(".jointlang-replay-pane canvas").bounding_box()
        assert box["width"] > 200 and box["height"] > 150
    assert asked == [] and tab.jointlang_errors == []


def test_the_course_site_works_from_file_with_the_network_cut(offline, tmp_path):
    from jointlang_kernel.viewer.site import build_site

    tab, asked = offline
    course = tmp_path / "course"
    course.mkdir()
    nbformat.write(_notebook(nbformat.v4.new_markdown_cell("# 1. Math first\n\n" + MATH)), course / "01_math.ipynb")
    nbformat.write(_notebook(nbformat.v4.new_markdown_cell("# 2. A run"), _view_cell(_ran())), course / "02_run.ipynb")
    index = build_site([course], tmp_path / "site")
    tab.goto(index.as_uri())
    assert tab.locator("ol.jointlang-course > li").all_inner_texts() == [
        "1. Math first · slides (0 replays)", "2. A run · slides (1 replay)"]
    tab.click("text=1. Math first")
    tab.wait_for_function("document.body.dataset.jointlangMath === '2'")
    tab.go_back()
    tab.click("ol.jointlang-course > li:nth-child(2) >> text=slides")
    tab.wait_for_function("document.body.dataset.jointlangReady === '1' && window.Reveal && Reveal.isReady()")
    assert tab.locator(".jointlang-replay").get_attribute("data-jointlang-ready") == "1"
    assert tab.url.endswith("/site/02_run.slides.html")
    assert asked == [] and tab.jointlang_errors == []


PICK = ('int box = PlaceBox(45, 0, 4, 4, 4, 0, "yellow"); SetJointAngle(3, 21); Grip(1);'
        "PushJointPoly(3, [0; -15; 7.5], 2); PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")


def _end_shot(tab, page, hidden=()) -> np.ndarray:
    """The replay's pane at the run's end, the scene nodes ``hidden`` (paths under the arm's root) not drawn."""
    from lab_harness import png_pixels

    _open(tab, page)
    tab.evaluate("""(hidden) => { const s = document.querySelector('.jointlang-scrub'); s.value = s.max;
        s.dispatchEvent(new Event('input'));
        const viewer = document.querySelector('.jointlang-replay').jointlangViewer;
        for (const path of hidden)
          viewer.scene_tree.find(['meshcat', 'jointlang', ...path.split('/')]).set_property('visible', false);
        viewer.set_dirty(); }""", list(hidden))
    tab.wait_for_function("document.querySelector('.jointlang-time').textContent !== 't = 0.00 s'")
    tab.evaluate("() => new Promise(r => requestAnimationFrame(() => requestAnimationFrame(r)))")
    return np.asarray(png_pixels(tab.locator(".jointlang-replay-box").screenshot()), dtype=int)[..., :3]


def _seen(tab, page, thing: str, hidden=()) -> int:
    """How many pixels of the pane ``thing`` (a scene path) takes up at the run's end: those that
    change when it is not drawn, with the nodes ``hidden`` not drawn either way."""
    shown = _end_shot(tab, page, hidden)
    gone = _end_shot(tab, page, [*hidden, thing])
    return int((np.abs(shown - gone).max(axis=-1) > 12).sum())


def test_the_held_block_shows_through_the_hand_in_3d(offline, tmp_path):
    """At the run's end most of the block in the gripper is seen with the hand drawn as without it
    (with the hand opaque, 12 of its 123 pixels were)."""
    from jointlang_kernel.session import Session

    tab, asked = offline
    session = Session("scara_gripper", workdir=tmp_path, warn=lambda text: None)
    session.execute(PICK)
    assert session.robot.workspace.held == 1
    n = session.robot.arm.n
    page = export_html(session, "end.html")
    at_hand = [f"frame{n}/hand", f"frame{n-1}/joint{n}"]
    with_hand, without = _seen(tab, page, "workspace/thing1"), _seen(tab, page, "workspace/thing1", at_hand)
    assert without > 30, without
    assert with_hand > 0.6 * without, (with_hand, without)
    assert asked == [] and tab.jointlang_errors == []
