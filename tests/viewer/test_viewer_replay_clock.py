"""The exported replay page's clock, played to the end in Debian's Chromium (offline, from file://):
it ends at the run's end time, 3.00 s for a 3.00 s run."""

from __future__ import annotations

import pytest

from lab_harness import chromium_page
from test_viewer_browser import PROGRAM, _chromium

pytestmark = pytest.mark.timeout(180)


def test_the_replay_clock_ends_at_the_run_end_time(tmp_path):
    from jointlang_kernel.session import Session
    from jointlang_kernel.viewer import export_html

    session = Session("two_link_planar", write=lambda text: None, workdir=tmp_path)
    session.execute(PROGRAM, cell=True)
    duration = session.robot.recording.duration - float(session.robot.recording.t[0])
    assert f"{duration:.2f}" == "3.00"
    page_path = export_html(session, "replay.html")
    with chromium_page(_chromium()) as page:
        page.context.set_offline(True)
        page.goto(page_path.as_uri())
        page.wait_for_function("document.body.dataset.jointlangReady === '1'", timeout=30_000)
        page.click("#jointlang-play")
        page.wait_for_function("document.getElementById('jointlang-play').textContent === 'Play'"
                               " && document.getElementById('jointlang-time').textContent !== 't = 0.00 s'",
                               timeout=30_000)
        assert page.inner_text("#jointlang-time") == "t = 3.00 s"
        assert float(page.eval_on_selector("#jointlang-scrub", "s => s.value")) == pytest.approx(duration)
