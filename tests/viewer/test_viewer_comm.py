"""What the browser sends a real jointlang kernel over the widgets' comm (jupyter_client comm_msg):
a slider drag of NaN, infinity, 1e308 or outside the joint range, a drag of an unknown joint, an
unknown message, an update of the values only the kernel sets, a %dh cell of 1e308 -- each is
refused with a JointLang message in the panel, the arm stays where it was, and the kernel goes on."""

from __future__ import annotations

import html

import pytest

from kernels import messages_until_idle, ok, start, stream

pytestmark = pytest.mark.timeout(300)

ANGLES = 'printf("%.3f %.3f\\n", GetJointAngle(1), GetJointAngle(2));'


@pytest.fixture(scope="module")
def kernel(tmp_path_factory):
    workdir = tmp_path_factory.mktemp("comm")
    km, kc = start("jointlang", workdir, workdir / "ipython")
    try:
        yield kc
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


def _models(messages) -> dict[str, dict]:
    """comm id -> widget state of every widget the messages opened."""
    return {m["content"]["comm_id"]: m["content"]["data"]["state"] for m in messages
            if m["msg_type"] == "comm_open" and "state" in m["content"].get("data", {})}


def _one(models, test) -> str:
    (found,) = [comm for comm, state in models.items() if test(state)]
    return found


def _classed(name):
    return lambda state: name in state.get("_dom_classes", [])


def _send(kc, comm_id: str, data: dict) -> list[dict]:
    """A comm message from the 'browser'; the kernel's IOPub messages in answer, up to its idle."""
    msg = kc.session.msg("comm_msg", {"comm_id": comm_id, "data": data})
    kc.shell_channel.send(msg)
    return messages_until_idle(kc, msg["header"]["msg_id"])


def _shown(messages, comm_id: str, key: str = "value") -> str:
    """The last ``key`` the kernel set on widget ``comm_id`` in these messages (HTML as text)."""
    values = [m["content"]["data"]["state"][key] for m in messages
              if m["msg_type"] == "comm_msg" and m["content"]["comm_id"] == comm_id
              and m["content"]["data"].get("method") == "update" and key in m["content"]["data"]["state"]]
    return html.unescape(values[-1]) if values else ""


def _latest(messages, comm_id: str, key: str):
    """The value of ``key`` the widget ``comm_id`` was opened with or last updated to."""
    values = [m["content"]["data"]["state"][key] for m in messages
              if m["msg_type"] in ("comm_open", "comm_msg") and m["content"]["comm_id"] == comm_id
              and key in m["content"]["data"].get("state", {})]
    return values[-1]


@pytest.fixture(scope="module")
def view(kernel):
    messages = ok(kernel, "%arm two_link_planar\n%view")
    models = _models(messages)
    controls = _one(models, lambda s: "joints" in s and "epoch" in s)
    return {"sliders": controls, "epoch": _latest(messages, controls, "epoch"), "messages": messages,
            "view": _one(models, lambda s: "overlay" in s and "camera_caption" in s)}


def _status(answer, view) -> str:
    """The status line the kernel set on the panel's controls in its answer."""
    return _shown(answer, view["sliders"], "status")


def test_a_view_opens_four_models_one_layout_shared_by_the_box_and_its_two_widgets(kernel, view):
    models = _models(view["messages"])
    names = sorted(state["_model_name"] for state in models.values())
    assert names == ["AnyModel", "AnyModel", "BoxModel", "LayoutModel"], names
    (layout,) = [comm for comm, state in models.items() if state["_model_name"] == "LayoutModel"]
    assert {state["layout"] for state in models.values() if "layout" in state} == {f"IPY_MODEL_{layout}"}
    again = _models(ok(kernel, "%view"))
    assert len(again) == 4


def _drag(view, joint, value, epoch=None) -> dict:
    return {"method": "custom", "content": {"type": "drag", "joint": joint, "value": value,
                                            "epoch": view["epoch"] if epoch is None else epoch}}


@pytest.mark.parametrize("data, says", [
    (lambda v: _drag(v, 1, None), "is not a number: None"),            # the browser's JSON of NaN
    (lambda v: _drag(v, 1, "NaN"), "is not a number: 'NaN'"),
    (lambda v: _drag(v, 1, 1e308), "is 1e+308, outside [-190, 190]"),
    (lambda v: _drag(v, 0, -400.0), "is -400, outside [-180, 180]"),
    (lambda v: _drag(v, 5, 10.0), "not one of 0..1"),
    (lambda v: {"method": "custom", "content": {"type": "fly"}}, "do not understand: type 'fly'"),
    (lambda v: {"method": "update", "state": {"values": [10.0, 20.0]}, "buffer_paths": []}, "only the kernel sets"),
    (lambda v: {"method": "destroy"}, "does not understand"),
], ids=["null", "string", "1e308", "out-of-range", "no-such-joint", "unknown-type", "update", "unknown-method"])
def test_a_bad_slider_message_is_refused_in_the_panel_and_the_arm_stays(kernel, view, data, says):
    answer = _send(kernel, view["sliders"], data(view))
    assert says in _status(answer, view)
    assert not [m for m in answer if m["msg_type"] == "error"]
    assert stream(ok(kernel, ANGLES)) == "0.000 180.000\n"


def test_an_unknown_message_to_the_3d_view_is_refused_in_the_panel(kernel, view):
    answer = _send(kernel, view["view"], {"method": "custom", "content": {"type": "teleport", "q": [1, 2]}})
    assert "the 3D view got a message it does not understand" in _status(answer, view)


def test_a_drag_of_the_current_run_moves_the_arm_and_one_from_before_a_run_does_not(kernel, view):
    answer = _send(kernel, view["sliders"], _drag(view, 0, 12.5))
    assert _status(answer, view) == ""
    assert stream(ok(kernel, ANGLES)) == "12.500 180.000\n"
    ok(kernel, "matrix c = [0; 6; -2];\nPushJointPoly(1, c, 3);\nStartTimer();")
    after = stream(ok(kernel, ANGLES))
    _send(kernel, view["sliders"], _drag(view, 0, 40.0))  # made on the page before the run
    assert stream(ok(kernel, ANGLES)) == after


def test_a_dh_cell_of_1e308_is_refused_and_the_arm_kept(kernel):
    models = _models(ok(kernel, "%dh"))
    cell = next(comm for comm, state in models.items()
                if state.get("_model_name") == "TextModel" and state.get("value") == "35.0")  # joint 1's a
    apply = _one(models, lambda s: s.get("_model_name") == "ButtonModel" and s.get("description") == "Apply")
    status = _one(models, _classed("jointlang-dh-status"))
    _send(kernel, cell, {"method": "update", "state": {"value": "1e308"}, "buffer_paths": []})
    answer = _send(kernel, apply, {"method": "custom", "content": {"event": "click"}})
    shown = _shown(answer, status)
    assert "joint 1: a = 1e+308 is too large" in shown and "internal error" not in shown
    assert stream(ok(kernel, 'printf("%d\\n", NumJoints());')) == "2\n"
    refused = _send(kernel, cell, {"method": "update", "state": {"value": 12}, "buffer_paths": []})
    assert "refused a value" in _shown(refused, status)


@pytest.mark.parametrize("content, says", [
    ({"type": "replay", "frame": None, "epoch": 1}, "the replay frame from the browser is not one of 0..4: None"),
    ({"type": "speed", "label": "<b>fast</b>"}, "the speed from the browser is not one of 0.25x"),
    ({"type": "trace", "value": "on"}, "the trace checkbox from the browser is not true or false: 'on'"),
    ({"type": "warp"}, "the view's controls got a message they do not understand: type 'warp'"),
], ids=["nan-frame", "unknown-speed", "string-trace", "unknown-type"])
def test_a_bad_control_message_is_refused_in_the_panel_and_the_kernel_goes_on(kernel, content, says):
    ok(kernel, "matrix c = [0; 6; -2];\nPushJointPoly(1, c, 0.3);\nStartTimer();")
    messages = ok(kernel, "%view")
    controls = _one(_models(messages), lambda s: "joints" in s and "epoch" in s)
    assert _latest(messages, controls, "replay_frames") == 5  # t = 0 to 0.4 s (the held-back end)
    content = dict(content, epoch=_latest(messages, controls, "epoch")) if "epoch" in content else content
    answer = _send(kernel, controls, {"method": "custom", "content": content})
    assert says in _shown(answer, controls, "status")
    assert not [m for m in answer if m["msg_type"] == "error"]
    assert stream(ok(kernel, 'printf("%d\\n", NumJoints());')) == "2\n"
