"""The ``%view`` controls and the ``%dh`` table, driven as the browser would drive them."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from jointlang_kernel.pacing import Pacing
from jointlang_kernel.robot.events import RobotObserver
from jointlang_kernel.robot.models import parse_arm
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.viewer import HeadlessView, dh_editor, view_panel
from jointlang_kernel.viewer.dh_table import BAD_CLASS
from jointlang_kernel.viewer.scene import frame_path, path_of
from jointlang_kernel.viewer.trace import TraceLayer

from viewer_helpers import act, browser_sends, browser_sets, drag, move, session_for


@pytest.fixture
def session(tmp_path):
    return session_for(Robot("two_link_planar"), tmp_path)


def _last_transform(panel, i):
    sent = [c for c in panel.view.window.replay()]
    from jointlang_kernel.viewer.view import decode

    command = next(decode(p) for p in sent if decode(p)["path"] == frame_path(i) and decode(p)["type"] == "set_transform")
    return np.asarray(command["matrix"], dtype=float).reshape(4, 4).T


def test_one_slider_per_joint_bounded_by_its_range(session):
    panel = view_panel(session).panel
    arm = session.robot.arm
    assert len(panel.sliders) == arm.n
    for slider, joint, value in zip(panel.sliders, arm.joints, session.robot.q):
        assert (slider.min, slider.max) == joint.range
        assert slider.value == value


def test_dragging_a_slider_moves_the_arm_and_the_view(session):
    panel = view_panel(session).panel
    drag(panel, 0, 60.0)
    assert session.robot.q[0] == 60.0
    np.testing.assert_allclose(_last_transform(panel, 2), session.robot.arm.frames([60.0, 180.0])[2], atol=1e-4)
    assert panel.controls.readout["rows"][0][2] == "60"


def test_sliders_are_disabled_during_a_run_and_end_at_its_final_pose(session):
    panel = view_panel(session).panel
    seen = []

    class Probe(RobotObserver):
        def ticks(self, robot, start, stop):
            seen.append(all(s.disabled for s in panel.sliders))

    session.robot.observers.append(Probe())
    move(session.robot, [90.0, 0.0], 3.0)
    assert seen and all(seen)
    assert not any(s.disabled for s in panel.sliders)
    assert [s.value for s in panel.sliders] == pytest.approx(list(session.robot.q))
    assert session.robot.q == pytest.approx([90.0, 0.0], abs=0.5)


def test_sliders_follow_the_arm_at_every_frame_of_a_run(session):
    panel = view_panel(session).panel
    frames, shown = [], []
    panel.view.frame_listeners.insert(0, lambda q, t: frames.append(list(q)))
    panel.view.frame_listeners.append(lambda q, t: shown.append([s.value for s in panel.sliders]))
    session.robot.pace = 0.1  # ten times real time: the stream's throttle makes a frame every 0.4 s
    move(session.robot, [90.0, -60.0], 3.0)
    assert len(frames) >= 5 and panel.view.last_stats.messages == len(frames) + 1  # + the final pose
    np.testing.assert_allclose(shown, frames)
    assert 10.0 < shown[len(shown) // 2][0] < 80.0  # mid-run, part of the way


def test_sliders_follow_a_full_speed_run_only_at_its_few_frames(session):
    panel = view_panel(session).panel
    changes = []
    panel.controls.observe(lambda change: changes.append(change["new"][0]), names="values")
    session.robot.pace = None  # full speed: the stream's frame every simulated second
    move(session.robot, [90.0, 0.0], 3.0)
    assert len(changes) == 3  # t = 1, 2 and 3 s; the final pose is the last frame's
    assert changes[-1] == session.robot.q[0]


def test_the_browser_writing_slider_values_back_never_moves_the_arm(session):
    panel = view_panel(session).panel
    session.robot.pace = 0.1
    move(session.robot, [90.0, 0.0], 3.0)
    after = session.robot.q.copy()
    assert after[0] != round(after[0] / 0.5) * 0.5  # the run ended between two slider steps
    browser_sets(panel.controls, {"values": [round(after[0] / 0.5) * 0.5, 0.5]})  # snapped, sent back
    np.testing.assert_array_equal(session.robot.q, after)
    assert panel.sliders[0].value == pytest.approx(after[0])
    assert "only the kernel sets" in panel.controls.status
    drag(panel, 0, 10.0)  # then a real drag
    assert session.robot.q[0] == 10.0 and session.robot.q[1] == after[1]


def test_a_drag_made_before_a_run_is_not_applied_after_it(session):
    panel = view_panel(session).panel
    epoch = panel.controls.epoch
    move(session.robot, [90.0, 0.0], 3.0)
    after = session.robot.q.copy()
    browser_sends(panel.controls, {"type": "drag", "joint": 1, "value": 20.0, "epoch": epoch})
    np.testing.assert_array_equal(session.robot.q, after)
    assert panel.controls.stale == 1 and panel.controls.status == ""


def test_readout_and_sliders_follow_a_live_run_together(session):
    panel = view_panel(session).panel
    values, sliders = [], []
    panel.controls.observe(lambda change: values.append(change["new"]), names="readout")
    panel.controls.observe(lambda change: sliders.append(change["new"]), names="values")
    session.robot.pace = None  # full speed: a frame every simulated second
    move(session.robot, [90.0, 0.0], 3.0)
    running = [v for v in values if "running" in v["clock"]]
    assert len(running) == len(sliders) == 3 and running[0]["clock"] == "t = 1.00 s (running)"
    for readout, q in zip(running, sliders):
        assert readout["rows"][0][2] == f"{float(q[0]):.2f}".rstrip("0").rstrip(".")
    assert values[-1]["clock"] == ""


def test_sliders_ignore_drags_during_a_run(session):
    panel = view_panel(session).panel

    class Drag(RobotObserver):
        def ticks(self, robot, start, stop):
            if start <= 3 < stop:
                drag(panel, 1, 20.0)

    session.robot.observers.append(Drag())
    move(session.robot, [90.0, 0.0], 3.0)
    assert panel.controls.status == ""
    assert session.robot.q == pytest.approx([90.0, 0.0], abs=0.5)


@pytest.mark.parametrize("value, says", [
    (float("nan"), "not a finite number"), (float("inf"), "not a finite number"), ("12", "not a number"),
    (None, "not a number"), (True, "not a number"), (400.0, "outside [-190, 190]"), (-1e308, "outside"),
])
def test_a_bad_slider_value_from_the_browser_is_refused_in_the_panel(session, value, says):
    panel = view_panel(session).panel
    before = session.robot.q.copy()
    drag(panel, 1, value)
    np.testing.assert_array_equal(session.robot.q, before)
    assert says in panel.controls.status and "slider 2 elbow" in panel.controls.status
    assert [s.value for s in panel.sliders] == list(before)


@pytest.mark.parametrize("content, says", [
    ({"type": "drag", "joint": 7, "value": 1.0, "epoch": 1}, "not one of 0..1"),
    ({"type": "drag", "joint": "1", "value": 1.0, "epoch": 1}, "not one of 0..1"),
    ({"type": "drag", "joint": 0, "value": 1.0}, "without its epoch"),
    ({"type": "jump", "joint": 0}, "do not understand"),
    ({}, "do not understand"),
])
def test_a_malformed_slider_message_is_refused_in_the_panel(session, content, says):
    panel = view_panel(session).panel
    before = session.robot.q.copy()
    browser_sends(panel.controls, content)
    np.testing.assert_array_equal(session.robot.q, before)
    assert says in panel.controls.status


@pytest.mark.parametrize("content, says", [
    ({"type": "trace", "value": "yes please"}, "the trace checkbox from the browser is not true or false"),
    ({"type": "keep", "value": 1}, "the keep-traces checkbox from the browser is not true or false"),
    ({"type": "axes"}, "the frame-axes checkbox from the browser is not true or false: None"),
    ({"type": "speed", "label": "11x"}, "the speed from the browser is not one of 0.25x, 0.5x"),
    ({"type": "speed", "label": 2}, "the speed from the browser is not one of"),
    ({"type": "replay", "frame": float("nan"), "epoch": None}, "the replay frame from the browser is not one of 0..21"),
    ({"type": "replay", "frame": 22}, "the replay frame from the browser is not one of 0..21: 22"),
    ({"type": "replay", "frame": 3, "epoch": "2"}, "a replay frame from the browser without its epoch"),
    ({"type": "explode"}, "the view's controls got a message they do not understand: type 'explode'"),
])
def test_a_malformed_control_message_is_refused_in_the_panel(session, content, says):
    panel = view_panel(session).panel
    move(session.robot, [90.0, 0.0], 2.0)  # 22 samples to replay (t = 0 to 2.1 s)
    before, trace, pace = session.robot.q.copy(), session.robot.trace, session.robot.pace
    if content["type"] == "replay":
        content.setdefault("epoch", panel.controls.epoch)
    browser_sends(panel.controls, content)
    assert says in panel.controls.status
    np.testing.assert_array_equal(session.robot.q, before)
    assert (session.robot.trace, session.robot.pace) == (trace, pace)
    assert len(session.robot.recording) == 22 and panel.controls.replay_frame == 21
    assert panel.controls.replay_label == "replay: t = 2.10 s of 2.10 s"


def test_unknown_messages_and_bad_settings_from_the_browser_are_refused_in_the_panel(session):
    from viewer_helpers import browser_message

    panel = view_panel(session).panel
    browser_sends(panel.widget, {"type": "teleport"})
    assert "does not understand" in panel.controls.status and "teleport" in panel.controls.status
    browser_message(panel.widget, {"method": "frobnicate"})
    assert "does not understand" in panel.controls.status
    browser_sets(panel.controls, {"trace": True})
    assert "tried to set trace of the ViewControls, which only the kernel sets" in panel.controls.status
    assert session.robot.trace is False and panel.controls.trace is False
    browser_sets(panel.controls, {"replay_frame": float("nan")})
    assert "only the kernel sets" in panel.controls.status
    browser_message(panel.controls, {"method": "frobnicate"})
    assert "the ViewControls got a message it does not understand" in panel.controls.status
    act(panel, "trace", value=True)  # a real click still works
    assert session.robot.trace is True and panel.controls.trace is True and panel.controls.status == ""


def test_home_button_returns_every_joint_home(session):
    panel = view_panel(session).panel
    session.robot.set_pose([10.0, 20.0])
    act(panel, "home")
    assert list(session.robot.q) == list(session.robot.arm.home())
    assert [s.value for s in panel.sliders] == list(session.robot.arm.home())


def test_reset_button_homes_and_clears_the_trace_and_the_limit_message(session):
    from types import SimpleNamespace

    from jointlang_kernel.viewer.view import decode

    panel = view_panel(session).panel
    act(panel, "trace", value=True)
    move(session.robot, [90.0, 0.0], 2.0)
    panel.view.set_overlay("joint 1 hit its limit")
    before = _trace_dots(SimpleNamespace(replayed=lambda: [decode(p) for p in panel.view.window.replay()]))
    act(panel, "reset")
    assert list(session.robot.q) == list(session.robot.arm.home())
    after = _trace_dots(SimpleNamespace(replayed=lambda: [decode(p) for p in panel.view.window.replay()]))
    assert before == len(session.robot.recording) and after == 0 and panel.widget.overlay == ""


def test_home_and_reset_are_ignored_during_a_run(session):
    panel = view_panel(session).panel
    seen = []

    class Click(RobotObserver):
        def ticks(self, robot, start, stop):
            if start <= 3 < stop:
                seen.append(panel.controls.running)
                act(panel, "home")
                act(panel, "reset")

    session.robot.observers.append(Click())
    move(session.robot, [90.0, 0.0], 3.0)
    assert seen == [True] and panel.controls.stale == 2 and panel.controls.status == ""
    assert session.robot.q == pytest.approx([90.0, 0.0], abs=0.5) and not panel.controls.running


def test_trace_checkbox_turns_the_robot_trace_on(session):
    panel = view_panel(session).panel
    act(panel, "trace", value=True)
    assert session.robot.trace is True and panel.controls.trace is True
    act(panel, "trace", value=False)
    assert session.robot.trace is False and panel.controls.trace is False


def test_frame_axes_checkbox_draws_the_frames(session):
    from jointlang_kernel.viewer.view import decode

    panel = view_panel(session).panel
    axes = path_of("frame1", "axes")

    def visible():
        return {c["path"]: c["value"] for c in map(decode, panel.view.window.replay())
                if c["type"] == "set_property" and c["property"] == "visible"}.get(axes)

    act(panel, "axes", value=True)
    assert panel.controls.axes is True and visible() is True
    act(panel, "axes", value=False)
    assert panel.controls.axes is False and visible() is False


def test_speed_control_changes_the_shared_pacing(session):
    pacing = Pacing({}, live_view=True)
    panel = view_panel(session, pacing=pacing).panel
    act(panel, "speed", label="2x")
    assert pacing.factor == 2.0 and session.robot.pace == 0.5 and panel.controls.speed == "2x"
    act(panel, "speed", label="max")
    assert pacing.factor is None and session.robot.pace is None and panel.controls.speed == "max"
    alone = view_panel(session).panel  # without a kernel the panel paces by itself
    act(alone, "speed", label="0.5x")
    assert session.robot.pace == 2.0 or alone.pacing.forced_max


def test_speed_control_shows_a_factor_set_with_percent_speed(session):
    pacing = Pacing({})
    pacing.set_factor(3.0)
    panel = view_panel(session, pacing=pacing).panel
    assert panel.controls.speed == "3x"
    assert panel.controls.speeds.index("3x") == panel.controls.speeds.index("2x") + 1
    pacing.set_factor(None)
    assert view_panel(session, pacing=pacing).panel.controls.speed == "max"


def test_speed_controls_show_a_factor_changed_elsewhere(session):
    pacing = Pacing({}, live_view=True)
    first, second = view_panel(session, pacing=pacing).panel, view_panel(session, pacing=pacing).panel
    pacing.set_factor(3.0, session.robot)  # %speed 3 after the views were shown
    assert first.controls.speed == second.controls.speed == "3x"
    assert "3x" in first.controls.speeds
    assert session.robot.pace == pytest.approx(1 / 3)
    act(second, "speed", label="0.5x")
    assert first.controls.speed == "0.5x" and session.robot.pace == 2.0


def _trace_dots(view) -> int:
    """Dots a viewer opened now would draw."""
    return sum(len(c["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]) // 3
               for c in view.replayed() if c["type"] == "set_object" and c["path"].startswith(TraceLayer.PATH))


def test_each_run_draws_a_fresh_trace(robot):
    view = HeadlessView(robot)
    robot.observers.append(view)
    robot.set_trace(True)
    move(robot, [90.0, 0.0], 2.0)
    first = _trace_dots(view)
    assert first == len(robot.recording)
    move(robot, [45.0, 30.0], 1.0)
    assert _trace_dots(view) == len(robot.recording) < first


def test_keeping_earlier_traces_adds_each_run_to_the_last(session):
    panel = view_panel(session).panel
    headless = HeadlessView(session.robot)
    session.robot.observers.append(headless)
    act(panel, "trace", value=True)
    act(panel, "keep", value=True)
    assert session.robot.keep_traces and panel.controls.keep is True
    move(session.robot, [90.0, 0.0], 2.0)
    first = len(session.robot.recording)
    move(session.robot, [45.0, 30.0], 1.0)
    assert _trace_dots(headless) == first + len(session.robot.recording)
    act(panel, "keep", value=False)
    move(session.robot, [0.0, 0.0], 1.0)
    assert _trace_dots(headless) == len(session.robot.recording)


def test_keep_checkboxes_of_every_panel_agree(session):
    first, second = view_panel(session).panel, view_panel(session).panel
    act(first, "keep", value=True)
    assert second.controls.keep is True
    session.robot.keep_traces = False
    session.robot.set_trace(session.robot.trace)
    assert first.controls.keep is False


def test_the_replay_clock_ends_at_the_run_end_time(session):
    panel = view_panel(session).panel
    move(session.robot, [90.0, 0.0], 3.0)
    assert panel.controls.replay_label == "replay: t = 3.00 s of 3.00 s"
    act(panel, "replay", frame=0)
    assert panel.controls.replay_label == "replay: t = 0.00 s of 3.00 s" and panel.controls.replay_frame == 0
    act(panel, "replay", frame=panel.controls.replay_frames - 1)
    assert panel.controls.replay_label == "replay: t = 3.00 s of 3.00 s"


def test_replay_slider_scrubs_the_last_run_without_moving_the_robot(session):
    panel = view_panel(session).panel
    assert panel.controls.replay_frames == 0
    move(session.robot, [90.0, 0.0], 2.0)
    assert panel.controls.replay_frames == len(session.robot.recording)
    assert panel.controls.replay_frame == len(session.robot.recording) - 1
    assert panel.controls.replay_interval == round(1000 * session.robot.recording.dt)  # the play timer's step
    act(panel, "replay", frame=5)
    expected = session.robot.arm.frames(session.robot.recording.pos[5])[2]
    np.testing.assert_allclose(_last_transform(panel, 2), expected, atol=1e-4)
    np.testing.assert_allclose(session.robot.q, session.robot.recording.pos[-1])


def test_a_replay_frame_of_an_earlier_run_is_not_applied(session):
    panel = view_panel(session).panel
    move(session.robot, [90.0, 0.0], 2.0)
    epoch = panel.controls.epoch
    move(session.robot, [0.0, 0.0], 1.0)
    act(panel, "replay", frame=5, epoch=epoch)
    assert panel.controls.stale == 1 and panel.controls.replay_frame == len(session.robot.recording) - 1
    assert panel.controls.status == ""


def test_a_mistake_in_a_control_shows_in_the_panel_not_as_a_traceback(session):
    from jointlang_kernel.errors import JointLangError

    def refuse(q):
        raise JointLangError("the arm is running", hint="wait for the run to end")

    session.robot.set_pose = refuse
    panel = view_panel(session).panel
    drag(panel, 1, 10.0)
    assert panel.controls.status == "the arm is running" and panel.controls.hint == "wait for the run to end"


def test_older_panels_stop_following_the_robot(session):
    panels = [view_panel(session).panel for _ in range(5)]
    live = [p for p in panels if p.view in session.robot.observers]
    assert live == panels[-3:]
    assert all(s.disabled for s in panels[0].sliders)
    assert panels[0].controls.retired.startswith("no longer live: only the 3 newest %view panels follow the arm")
    assert panels[-1].controls.retired == ""
    act(panels[0], "home")  # a page that still sends: nothing moves
    act(panels[0], "trace", value=True)
    assert panels[0].controls.stale == 2 and session.robot.trace is False


# ------------------------------------------------------------------------------- %dh

def _cell(editor, row, key):
    return editor.cells[row][key]


def test_dh_table_shows_the_arm(session):
    editor = dh_editor(session).editor
    assert len(editor.cells) == 2
    assert float(_cell(editor, 0, "a").value) == 35.0
    assert float(_cell(editor, 1, "max").value) == 190.0


def test_apply_rebuilds_the_arm_and_its_views(session):
    panel = view_panel(session).panel
    editor = dh_editor(session).editor
    _cell(editor, 1, "a").value = "20"
    editor.apply_button.click()
    assert session.robot.arm.joints[1].a == 20.0
    np.testing.assert_allclose(_last_transform(panel, 2), session.robot.arm.frames(session.robot.q)[2], atol=1e-4)
    assert "applied" in editor.status.value


def test_bad_values_are_marked_in_the_table_and_nothing_changes(session):
    editor = dh_editor(session).editor
    before = session.robot.arm
    _cell(editor, 0, "d").value = "abc"
    _cell(editor, 1, "min").value = "200"
    editor.apply_button.click()
    assert session.robot.arm is before
    assert BAD_CLASS in _cell(editor, 0, "d")._dom_classes
    assert BAD_CLASS in _cell(editor, 1, "min")._dom_classes
    assert BAD_CLASS not in _cell(editor, 0, "a")._dom_classes
    assert "joint 1: &#x27;abc&#x27; is not a number" in editor.status.value
    _cell(editor, 0, "d").value = "0"
    _cell(editor, 1, "min").value = "-190"
    editor.apply_button.click()
    assert BAD_CLASS not in _cell(editor, 0, "d")._dom_classes


def test_save_writes_a_toml_that_loads_back_to_the_edited_arm(session, tmp_path):
    editor = dh_editor(session).editor
    _cell(editor, 0, "max_accel").value = "90"
    editor.file_name.value = "my_arm.toml"
    editor.save_button.click()
    saved = tmp_path / "my_arm.toml"
    arm = parse_arm(saved.read_text())
    assert arm.joints[0].max_accel == 90.0 and arm.joints[1].a == 35.0
    assert "saved my_arm.toml" in editor.status.value


def test_save_proposes_a_name_of_its_own_not_the_shipped_arms(session, tmp_path):
    from jointlang_kernel.robot.models import available_arms

    editor = dh_editor(session).editor
    assert editor.file_name.value == "two_link_planar_edited.toml"
    assert editor.arm_name.value == "two_link_planar_edited"
    _cell(editor, 1, "a").value = "20"
    editor.save_button.click()
    saved = tmp_path / "two_link_planar_edited.toml"
    assert parse_arm(saved.read_text()).name == "two_link_planar_edited"
    again = dh_editor(session).editor  # that file exists now: the next proposal does not overwrite it
    assert again.file_name.value == "two_link_planar_edited_2.toml"
    assert Path(again.file_name.value).stem not in available_arms()


def test_a_saved_description_says_what_was_edited(session, tmp_path):
    shipped = session.robot.arm.description
    editor = dh_editor(session).editor
    _cell(editor, 1, "a").value = "20"
    _cell(editor, 0, "max_accel").value = "90"
    editor.save_button.click()
    arm = parse_arm((tmp_path / "two_link_planar_edited.toml").read_text())
    assert shipped and arm.description != shipped
    assert arm.description == ("two_link_planar edited with %dh: joint 1 (shoulder) max_accel "
                               f"{session.robot.arm.joints[0].max_accel:g} -> 90; joint 2 (elbow) a 35 -> 20")


def test_a_description_lists_added_and_removed_joints(session):
    from jointlang_kernel.viewer.dh_table import edit_description

    editor = dh_editor(session).editor
    editor.add_button.click()
    grown = editor.edited_arm()
    assert grown.description.endswith("joint 3 (joint3) added")
    assert edit_description(grown, session.robot.arm).endswith("joint 3 (joint3) removed")


def test_apply_without_edits_keeps_the_arm_and_its_name(session):
    before = session.robot.arm
    editor = dh_editor(session).editor
    editor.apply_button.click()
    assert session.robot.arm is before and session.robot.arm.name == "two_link_planar"


def test_save_refuses_a_path_outside_the_working_directory(session, tmp_path):
    editor = dh_editor(session).editor
    editor.file_name.value = "../elsewhere.toml"
    editor.save_button.click()
    assert not (tmp_path.parent / "elsewhere.toml").exists()
    assert "plain file name" in editor.status.value


def test_joints_can_be_added_and_removed_before_apply(session):
    editor = dh_editor(session).editor
    editor.add_button.click()
    assert len(editor.cells) == 3
    _cell(editor, 2, "type").value = "prismatic"
    _cell(editor, 2, "min").value = "0"
    _cell(editor, 2, "max").value = "20"
    _cell(editor, 2, "home").value = "5"
    editor.apply_button.click()
    assert [j.type for j in session.robot.arm.joints] == ["revolute", "revolute", "prismatic"]
    editor.remove_button.click()
    editor.remove_button.click()
    editor.remove_button.click()  # the last joint stays
    assert len(editor.cells) == 1
    assert "at least one joint" in editor.status.value


def test_arm_model_errors_point_at_their_cells():
    from jointlang_kernel.viewer.dh_table import cells_of_error

    assert cells_of_error("joint 2 ('elbow'): field 'range' max must be finite, got inf") == [(1, "max")]
    assert cells_of_error("joint 1: field 'range' has min > max (3 > 1)") == [(0, "min"), (0, "max")]
    assert cells_of_error("joint 3 ('pen'): field 'max_accel' must be positive, got 0") == [(2, "max_accel")]
    assert cells_of_error("paper: field 'u' must be perpendicular to 'normal'") == []


def test_apply_keeps_the_table_the_gripper_and_the_link_radii_the_table_does_not_show(tmp_path):
    session = session_for(Robot("scara_gripper"), tmp_path)
    before = session.robot.arm
    assert before.stands_on_table and before.link_radii
    editor = dh_editor(session).editor
    _cell(editor, 0, "max_accel").value = "150"
    editor.apply_button.click()
    after = session.robot.arm
    assert after.joints[0].max_accel == 150.0
    assert (after.stands_on_table, after.table_z, after.grip_tolerance, after.link_radii) == \
        (True, before.table_z, before.grip_tolerance, before.link_radii)
    editor.add_button.click()
    grown = editor.edited_arm()
    assert grown.n == before.n + 1 and grown.link_radii == before.link_radii + before.link_radii[-1:]


@pytest.mark.parametrize("key, text", [("a", "1e308"), ("d", "-1e7"), ("theta", "1e300"), ("max_accel", "1e9"),
                                       ("min", "-inf"), ("home", "nan")])
def test_apply_refuses_a_huge_or_non_finite_cell_and_keeps_the_arm(session, key, text):
    panel = view_panel(session).panel
    editor = dh_editor(session).editor
    before = session.robot.arm
    _cell(editor, 0, key).value = text
    editor.apply_button.click()
    assert session.robot.arm is before
    assert BAD_CLASS in _cell(editor, 0, key)._dom_classes
    assert "internal error" not in editor.status.value and "joint 1" in editor.status.value
    assert panel.controls.status == ""


def test_a_bad_setting_of_a_dh_cell_from_the_browser_is_refused_under_the_table(session):
    editor = dh_editor(session).editor
    browser_sets(_cell(editor, 0, "a"), {"value": 12})
    assert "refused a value" in editor.status.value
    browser_sends(editor.apply_button, {"event": "explode"})
    assert "does not understand" in editor.status.value and session.robot.arm.joints[0].a == 35.0
    browser_sends(editor.apply_button, {"event": "click"})  # a real click still applies
    assert "applied" in editor.status.value


MARKUP = "<img src=x onerror=window.__pwned=1>"


def test_names_from_an_arm_file_reach_the_panel_escaped(tmp_path):
    text = (f'name = "{MARKUP}"\nlength_unit = "{MARKUP}"\n'
            '[[joints]]\nname = "<b>shoulder</b>"\ntype = "revolute"\ntheta = 0\nd = 0\na = 35\nalpha = 0\n'
            'range = [-190, 190]\nmax_accel = 100\nhome = 0\n')
    robot = Robot(parse_arm(text, "evil.toml"))
    panel = view_panel(session_for(robot, tmp_path)).panel
    # text for the page's textContent, which is all view_controls.js writes (the browser test checks it)
    assert panel.controls.arm == MARKUP and panel.controls.readout["rows"][0][1] == "<b>shoulder</b>"
    assert panel.controls.readout["hand"].endswith(MARKUP)
    assert panel.sliders[0].description == "1 <b>shoulder</b>"
    editor = dh_editor(session_for(robot, tmp_path)).editor
    _cell(editor, 0, "a").value = "x"
    editor.apply_button.click()
    assert "<img" not in editor.status.value
