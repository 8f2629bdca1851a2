"""An arm file's names are text, never markup, in real JupyterLab (Debian's Chromium): an arm named
``<img src=x onerror=window.__pwned=1>``, with joints and length unit named alike, loaded by
``%arm`` and shown by ``%view`` (title, sliders, readout), ``%dh`` (its arm name field and table)
and the page ``%export html`` writes: each shows the name as text and no handler ever runs."""

from __future__ import annotations

import pytest

from lab_harness import chromium_page, jupyterlab, notebook_json
from test_viewer_browser import _chromium, _run_cell
from lab_harness import wait_for_kernel

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

NAME = "<img src=x onerror=window.__pwned=1>"
JOINT = "<img src=y onerror=window.__pwned=2>"
UNIT = "<img src=z onerror=window.__pwned=3>"


def _arm_file() -> str:
    joints = "".join(
        f'[[joints]]\nname = "{JOINT}{i}"\ntheta = 0.0\nd = 0.0\na = 35.0\nalpha = 0.0\n'
        f"range = [-190.0, 190.0]\nmax_accel = 180.0\nhome = 0.0\n\n" for i in (1, 2))
    return f'name = "{NAME}"\nlength_unit = "{UNIT}"\ndt = 0.1\n\n' + joints


CELLS = ["%arm evil.toml\n%view", "%dh",
         "matrix c = [0; 60; -20];\nPushJointPoly(1, c, 3);\nStartTimer();", "%export html replay.html"]

PWNED = "() => typeof window.__pwned"
INJECTED = "() => document.querySelectorAll('img[src=\"x\"], img[src=\"y\"], img[src=\"z\"]').length"


def test_names_from_an_arm_file_are_shown_as_text_by_view_dh_and_the_exported_page():
    with jupyterlab() as lab, chromium_page(_chromium()) as page:
        (lab.root / "evil.toml").write_text(_arm_file())
        (lab.root / "markup.ipynb").write_text(notebook_json(CELLS, "jointlang", "jointlang"))
        page.goto(lab.url("lab/tree/markup.ipynb"))
        wait_for_kernel(page)
        for i in range(len(CELLS)):
            _run_cell(page, i)
        page.wait_for_selector(".jointlang-view-panel .jointlang-readout", timeout=60_000)
        page.wait_for_selector(".jointlang-dh-editor", timeout=60_000)
        page.wait_for_timeout(1500)  # any image the markup made would have failed to load by now
        panel = page.inner_text(".jointlang-view-panel")
        assert NAME in panel and f"{JOINT}1" in panel and UNIT in panel, panel
        assert f"1 {JOINT}1" in page.inner_text(".jointlang-joint-slider")
        field = page.evaluate("() => [...document.querySelectorAll('.jointlang-dh-editor input')].map(i => i.value)")
        assert NAME in field and f"{JOINT}2" in field, field
        assert page.evaluate(INJECTED) == 0
        assert page.evaluate(PWNED) == "undefined"
        assert (lab.root / "replay.html").is_file()

        exported = page.context.new_page()
        exported.goto((lab.root / "replay.html").as_uri())
        exported.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)
        exported.wait_for_timeout(1000)
        assert NAME in exported.inner_text("body") or NAME in exported.title()
        assert exported.evaluate(INJECTED) == 0
        assert exported.evaluate(PWNED) == "undefined"


def test_a_stored_view_of_such_an_arm_shows_its_picture_in_a_notebook_jupyterlab_does_not_trust(tmp_path):
    """The notebook is written here, not saved by JupyterLab: untrusted, so its HTML goes through
    JupyterLab's sanitizer.  The stored view's SVG image still shows the arm (its orange links), its
    caption shows the name as text, and nothing the name holds runs."""
    import nbformat

    from jointlang_kernel.robot.robot import Robot
    from jointlang_kernel.viewer.publish import stored_view_bundle
    from lab_harness import arm_pixels
    from viewer_helpers import move

    arm = tmp_path / "evil.toml"
    arm.write_text(_arm_file())
    robot = Robot(str(arm))
    robot.set_trace(True)
    move(robot, [60.0, -40.0], 2.0)
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}
    nb.cells = [nbformat.v4.new_code_cell("%view", outputs=[
        nbformat.v4.new_output("display_data", data=stored_view_bundle(robot))])]
    with jupyterlab() as lab, chromium_page(_chromium()) as page:
        (lab.root / "untrusted.ipynb").write_text(nbformat.writes(nb))
        page.goto(lab.url("lab/tree/untrusted.ipynb"))
        image = "img[src^='data:image/svg+xml;base64,']"
        page.wait_for_function(f"() => {{ const i = document.querySelector(\"{image}\");"
                               " return !!i && i.complete && i.naturalWidth > 0; }", timeout=60_000)
        trusted = page.evaluate("() => window.jupyterapp.shell.currentWidget.content.model.cells.get(0).trusted")
        assert trusted is False
        page.wait_for_timeout(1500)  # any image the markup made would have failed to load by now
        assert arm_pixels(page.locator(image).first.screenshot()) > 100
        assert NAME in page.inner_text(".jp-OutputArea-output")
        assert page.evaluate(INJECTED) == 0
        assert page.evaluate(PWNED) == "undefined"
