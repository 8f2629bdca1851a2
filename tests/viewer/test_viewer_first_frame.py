"""A paced run holds its clock until a view draws, in a real jointlang kernel over jupyter_client
(the test plays the page: it answers the kernel's comm messages).

Before t = 0 the kernel asks the view ``{"type": "run", "id": n}``; no frame of the run is sent
before the page answers ``{"type": "drawing", "id": n}`` -- an answer heard while the cell runs,
on ipykernel's shell channel thread, with no busy or idle status of its own before the cell's end
(a page would take that idle for the kernel's); a page that made the model but never draws gets the
run anyway, with a ``warning: `` line; a kernel no page shows (no ``model`` message) does not wait
for one.  The ``%view`` cell itself ends only once its view draws.  The simulated results are the
same every way."""

from __future__ import annotations

import time

import pytest

from kernels import ok, reply_to, start, stream

pytestmark = pytest.mark.timeout(300)

RUN = "matrix c = [0; 20; -6.6667];\nPushJointPoly(1, c, 3);\nStartTimer();"
ANGLE = 'printf("%.4f\\n", GetJointAngle(1));'


@pytest.fixture
def kernel(tmp_path):
    km, kc = start("jointlang", tmp_path, tmp_path / "ipython", speed="4")  # paced: a 3 s run in 0.75 s
    try:
        yield kc
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def _view_comm(messages) -> str:
    return next(m["content"]["comm_id"] for m in messages if m["msg_type"] == "comm_open"
                and "overlay" in m["content"]["data"].get("state", {}))


def _page_says(kc, comm_id: str, content: dict) -> None:
    kc.shell_channel.send(kc.session.msg("comm_msg", {"comm_id": comm_id,
                                                      "data": {"method": "custom", "content": content}}))


def _custom(msg, comm_id):
    if msg["msg_type"] != "comm_msg" or msg["content"]["comm_id"] != comm_id:
        return None
    data = msg["content"]["data"]
    return data.get("content") if data.get("method") == "custom" else None


def _run_as_page(kc, comm_id, *, model: bool, drawing: bool, hold: float = 0.6, statuses: list | None = None):
    """Run RUN with the 'page' answering as told; (frames sent before the answer, frames after,
    stderr, the cell's reply status).  ``statuses``: gets the parent message type of every status
    the kernel sent until the cell's idle."""
    msg_id = kc.execute(RUN)
    before, after, stderr = 0, 0, ""
    answered = not drawing
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        msg = kc.get_iopub_msg(timeout=30)
        if statuses is not None and msg["msg_type"] == "status":
            statuses.append((msg["parent_header"].get("msg_type"), msg["content"]["execution_state"]))
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        content = _custom(msg, comm_id)
        if content and content.get("type") == "run":
            if model:
                _page_says(kc, comm_id, {"type": "model"})
            if drawing:
                time.sleep(hold)  # the page is still loading the viewer
                _page_says(kc, comm_id, {"type": "drawing", "id": content["id"]})
                answered = True
        elif content and content.get("type") == "commands":
            if answered:
                after += 1
            else:
                before += 1
        elif msg["msg_type"] == "stream" and msg["content"]["name"] == "stderr":
            stderr += msg["content"]["text"]
        elif msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            break
    return before, after, stderr, reply_to(kc, msg_id)["content"]["status"]


def test_a_paced_run_sends_no_frame_before_the_view_draws(kernel):
    comm = _view_comm(ok(kernel, "%arm two_link_planar\n%view"))
    before, after, stderr, status = _run_as_page(kernel, comm, model=True, drawing=True)
    assert status == "ok" and before == 0 and after >= 12, (before, after)
    assert "warning:" not in stderr
    held = stream(ok(kernel, ANGLE))
    ok(kernel, "%pose 0 180")
    _run_as_page(kernel, comm, model=True, drawing=False)  # not held: runs after the bound
    assert stream(ok(kernel, ANGLE)) == held != "0.0000\n"  # the wait is before t = 0, never in results


def test_a_view_that_never_draws_gets_the_run_after_the_bound_with_a_warning(kernel):
    comm = _view_comm(ok(kernel, "%arm two_link_planar\n%view"))
    _before, after, stderr, status = _run_as_page(kernel, comm, model=True, drawing=False)
    assert status == "ok" and after >= 12
    assert stderr.startswith("warning: the 3D view was not drawing after 2 s; the run started without it")


def test_a_view_no_page_shows_does_not_hold_the_run(kernel):
    comm = _view_comm(ok(kernel, "%arm two_link_planar\n%view"))
    _before, after, stderr, status = _run_as_page(kernel, comm, model=False, drawing=False)
    assert status == "ok" and after >= 12 and stderr == ""


def test_the_drawing_answer_heard_during_a_run_reports_no_idle_before_the_cell_ends(kernel):
    comm = _view_comm(ok(kernel, "%arm two_link_planar\n%view"))
    statuses: list = []
    before, after, _stderr, status = _run_as_page(kernel, comm, model=True, drawing=True, statuses=statuses)
    assert status == "ok" and before == 0 and after >= 12
    assert statuses == [("execute_request", "busy"), ("execute_request", "idle")], statuses


def test_the_view_cell_ends_once_its_view_draws(kernel):
    ok(kernel, "%arm two_link_planar")
    msg_id = kernel.execute("%view")
    comm, answered, events = None, False, []
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        msg = kernel.get_iopub_msg(timeout=30)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        if msg["msg_type"] == "comm_open" and "overlay" in msg["content"]["data"].get("state", {}):
            comm = msg["content"]["comm_id"]
            _page_says(kernel, comm, {"type": "model"})
        content = _custom(msg, comm) if comm else None
        if content and content.get("type") == "run":
            time.sleep(0.6)  # the page is still loading the viewer
            _page_says(kernel, comm, {"type": "drawing", "id": content["id"]})
            answered = True
            events.append("answered")
        elif msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            events.append("idle")
            break
    assert reply_to(kernel, msg_id)["content"]["status"] == "ok"
    assert answered and events == ["answered", "idle"], events
