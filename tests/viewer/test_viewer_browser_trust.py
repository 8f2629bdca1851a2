"""Only the user moves the arm from the browser, checked in real JupyterLab with Debian's Chromium.

Run All of a notebook whose two paced runs end between slider steps (the elbow at 0.4 deg, the
shoulder at 31.36 deg, past 30 as its acceleration limit makes it catch up): the sliders show those poses, and nothing the page sends back -- the
sliders' values rounded to their 0.5 deg step, late after the runs -- moves the arm; the angles
printed at the end and again 3 s later are those of the headless ``jointlang run`` of the same
program.  Then a drag the user makes on a slider does move the arm.
"""

from __future__ import annotations

import subprocess
import sys

import pytest

from lab_harness import REPO, chromium_page, jupyterlab, notebook_json
from test_viewer_browser import _chromium, _run_all, _run_cell, _wait_for_cell
from lab_harness import wait_for_kernel

pytestmark = [pytest.mark.timeout(300), pytest.mark.slow, pytest.mark.browser]

ELBOW = "// the elbow from 180 to 0.2 deg in 3 s\nmatrix e = [0; 6*(-179.8)/9; -6*(-179.8)/27];\n" \
        "PushJointPoly(2, e, 3);\nStartTimer();\n"
SHOULDER = "// the shoulder from 0 to 30 deg in 2 s\nmatrix s = [0; 6*30/4; -6*30/8];\n" \
           "PushJointPoly(1, s, 2);\nStartTimer();\n"
PRINT = 'printf("%.3f, %.3f\\n", GetJointAngle(1), GetJointAngle(2));'
CELLS = ["%arm two_link_planar\n%view", ELBOW, SHOULDER, PRINT]


# The same motion as one program for `jointlang run`: the shoulder rests while the elbow moves, then
# moves as the second cell moves it; Wait() lets the run end before the print.
HEADLESS = ("matrix e = [0; 6*(-179.8)/9; -6*(-179.8)/27];\nPushJointPoly(2, e, 3);\n"
            "matrix rest = [0];\nPushJointPoly(1, rest, 3);\n"
            "matrix s = [0; 6*30/4; -6*30/8];\nPushJointPoly(1, s, 2);\nStartTimer();\nWait(6);\n" + PRINT + "\n")


def _headless(tmp_path) -> tuple[float, float]:
    """What ``jointlang run`` prints for the same motion (no view, no browser)."""
    program = tmp_path / "program.jc"
    program.write_text(HEADLESS)
    out = subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", "run", str(program)], cwd=tmp_path,
                         env={"PYTHONPATH": str(REPO), "PATH": "/usr/bin:/bin"}, capture_output=True, text=True,
                         check=True).stdout
    first, second = out.strip().split(", ")
    return float(first), float(second)


def _printed(page, index: int) -> tuple[float, float]:
    text = page.evaluate(
        "(i) => window.jupyterapp.shell.currentWidget.content.widgets[i].node"
        ".querySelector('.jp-OutputArea-output').innerText", index)
    first, second = text.strip().split(", ")
    return float(first), float(second)


def _slider_values(page) -> list[float]:
    return [float(v) for v in page.evaluate(
        "() => [...document.querySelectorAll('.jointlang-joint-value')].map(e => e.textContent)")]


def test_run_all_prints_the_headless_angles_and_only_a_drag_moves_the_arm(tmp_path):
    expected = _headless(tmp_path)
    assert expected[1] == pytest.approx(0.4, abs=0.05) and expected[0] != round(expected[0] * 2) / 2
    with jupyterlab() as lab, chromium_page(_chromium()) as page:
        (lab.root / "trust.ipynb").write_text(notebook_json(CELLS, "jointlang", "jointlang"))
        page.goto(lab.url("lab/tree/trust.ipynb"))
        wait_for_kernel(page)
        readouts: list[list[float]] = []  # the joint values of each readout the page showed
        page.expose_function("jointlangReadout", lambda values: readouts.append(values))
        _run_all(page)
        page.wait_for_selector(".jointlang-readout", timeout=60_000)
        page.evaluate("""() => {
            const seen = () => window.jointlangReadout([...document.querySelectorAll('.jointlang-readout tr')]
                .map(row => Number(row.cells[2].textContent)));
            new MutationObserver(seen).observe(document.querySelector('.jointlang-view-panel'),
                                               {subtree: true, childList: true, characterData: true});
        }""")
        _wait_for_cell(page, 3)
        assert _printed(page, 3) == pytest.approx(expected, abs=0.01)
        page.wait_for_timeout(3000)  # anything the page sends back after the runs has reached the kernel
        _run_cell(page, 3)
        assert _printed(page, 3) == pytest.approx(expected, abs=0.01)
        assert _slider_values(page) == pytest.approx([round(v, 1) for v in expected], abs=0.051)
        # the readout followed the runs and never showed the elbow pulled back up after its run
        assert len(readouts) >= 10, readouts
        assert not [q for q in readouts if q[0] > 1 and q[1] > 1], readouts

        # a drag the user makes moves the arm (the shoulder's track, clicked near its left end)
        track = page.locator(".jointlang-joint-slider .jointlang-joint-input").first.bounding_box()
        assert track is not None
        page.mouse.click(track["x"] + track["width"] * 0.25, track["y"] + track["height"] / 2)
        page.wait_for_function("() => document.querySelector('.jointlang-joint-value').textContent"
                               f" !== '{expected[0]:.1f}'", timeout=30_000)
        shown = _slider_values(page)[0]
        _run_cell(page, 3)
        dragged = _printed(page, 3)
        assert dragged[0] == pytest.approx(shown, abs=0.051) and dragged[0] < 0
        assert dragged[1] == pytest.approx(expected[1], abs=0.01)
