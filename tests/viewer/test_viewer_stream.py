"""Live runs: one message per frame, frames bounded per simulated second, trace dots, the limit overlay."""

from __future__ import annotations

import numpy as np
import pytest

from jointlang_kernel.errors import LimitSwitchError
from jointlang_kernel.robot.models import load_arm
from jointlang_kernel.robot.recording import Recording
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.viewer import HeadlessView
from jointlang_kernel.viewer.scene import ROOT, frame_path
from jointlang_kernel.viewer.stream import FULL_SPEED_INTERVAL, MAX_WALL_FPS, frame_interval

from viewer_helpers import move, queue_move


def _paced(robot, pace, seconds=3.0, end=(90.0, 0.0)):
    """A view told of a run as the robot tells it at ``pace``, without waiting the wall time."""
    move(robot, end, seconds)
    view = HeadlessView(robot)
    robot.pace = pace
    before = len(view.messages)
    view.run_started(robot)
    for k in range(1, len(robot.recording)):
        view.ticks(robot, k, k + 1)   # one tick per block, as a paced run tells them
    view.run_ended(robot)
    return view, view.messages[before:]


def _run(robot, seconds=3.0, end=(90.0, 0.0)):
    view = HeadlessView(robot)
    robot.observers.append(view)
    before = len(view.messages)
    move(robot, end, seconds)
    return view, view.messages[before:]


def test_paced_runs_of_a_tenth_second_arm_send_one_message_per_tick(robot):
    view, messages = _paced(robot, 1.0, seconds=3.0)
    ticks = len(robot.recording) - 1
    assert ticks >= 30
    assert len(messages) == ticks + 1  # a frame per tick, plus the final pose
    assert view.last_stats.messages == ticks + 1


def test_full_speed_runs_send_about_one_frame_per_simulated_second(robot):
    robot.pace = None
    view, messages = _run(robot, seconds=60.0)
    assert 60 / FULL_SPEED_INTERVAL - 1 <= len(messages) <= 60 / FULL_SPEED_INTERVAL + 2
    assert view.last_stats.messages_per_second <= 1.0 / FULL_SPEED_INTERVAL + 0.05


def test_fast_pace_is_throttled_to_the_wall_frame_rate():
    arm = load_arm("two_link_planar")
    robot = Robot(arm.__class__(**{**arm.__dict__, "dt": 0.01}))
    robot.pace = 0.1  # ten times faster than real time: 10 simulated seconds in 1 wall second
    view = HeadlessView(robot)
    interval = frame_interval(0.01, 0.1)
    assert interval == pytest.approx(1.0 / (MAX_WALL_FPS * 0.1))
    # drive the observer with a 10 s recording, tick by tick, as the robot does
    rec = Recording.for_arm(robot.arm)
    robot.recording = rec
    before = len(view.messages)
    view.run_started(robot)
    for k in range(1001):
        rec.append([k * 0.01], robot.q[None], np.zeros((1, 2)), np.zeros((1, 2)), robot.arm.hands(robot.q[None]), [False])
        view.ticks(robot, k, k + 1)
    view.run_ended(robot)
    sent = len(view.messages) - before
    assert 10.0 / interval - 1 <= sent <= 10.0 / interval + 2  # MAX_WALL_FPS frames per wall second


def test_streamed_frames_end_at_the_final_pose(robot):
    robot.pace = None
    view, messages = _run(robot, seconds=4.7, end=(90.0, 0.0))
    last = [c for c in view.commands if c["path"] == frame_path(robot.arm.n)][-1]
    matrix = np.asarray(last["matrix"], dtype=float).reshape(4, 4).T
    np.testing.assert_allclose(matrix[:3, 3], robot.arm.hand([90.0, 0.0]), atol=1e-4)


def test_bytes_per_simulated_second_stay_bounded_with_the_trace_on(robot):
    robot.set_trace(True)
    view, messages = _paced(robot, 1.0, seconds=30.0)
    stats = view.last_stats
    assert stats.bytes == sum(len(p) for m in messages for p in m)
    assert stats.bytes_per_second < 12_000
    assert stats.messages_per_second <= 1.0 / robot.arm.dt + 1


def test_trace_has_a_dot_at_the_hand_for_every_tick(robot):
    robot.set_trace(True)
    view, _ = _paced(robot, 1.0, seconds=2.5)
    chunks = [c for c in view.commands if c["type"] == "set_object" and c["path"].startswith(f"{ROOT}/trace/")]
    positions = np.concatenate([
        np.asarray(c["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]).reshape(-1, 3)
        for c in chunks
    ])
    np.testing.assert_allclose(positions, robot.recording.hand, atol=1e-4)


def test_no_dots_while_the_trace_is_off(robot):
    view, _ = _run(robot, seconds=2.0)
    assert not any(c["path"].startswith(f"{ROOT}/trace/") for c in view.commands if c["type"] == "set_object")


def test_pen_arm_leaves_ink_only_where_the_pen_touches_the_paper():
    robot = Robot("pen_arm")
    robot.set_trace(True)
    view = HeadlessView(robot)
    robot.observers.append(view)
    robot.set_pose([90.0, 90.0, 0.0])
    queue_move(robot, [90.0, 90.0, 10.0], 1.5)   # pen down
    queue_move(robot, [60.0, 100.0, 10.0], 2.0)  # draw
    queue_move(robot, [60.0, 100.0, 1.0], 1.5)   # pen up
    robot.start()
    robot.finish()
    chunks = [c for c in view.commands if c["type"] == "set_object" and c["path"].startswith(f"{ROOT}/trace/")]
    inked = np.concatenate([
        np.asarray(c["object"]["geometries"][0]["data"]["attributes"]["position"]["array"]).reshape(-1, 3)
        for c in chunks
    ])
    touching = robot.arm.paper.contact(robot.recording.hand)
    assert 0 < len(inked) == int(touching.sum()) < len(robot.recording)
    # ink sits on the sheet (a hair above it so it is not hidden in its surface)
    heights = robot.arm.paper.coordinates(inked)[:, 2]
    assert np.all((heights > 0) & (heights < 0.5))


def test_turning_the_trace_on_again_clears_the_old_dots(robot):
    robot.set_trace(True)
    view, _ = _run(robot, seconds=1.0)
    robot.set_trace(False)
    robot.set_trace(True)
    assert view.commands[-1] == {"type": "delete", "path": f"{ROOT}/trace"}
    assert not [c for c in view.replayed() if c["path"].startswith(f"{ROOT}/trace/")]


def test_limit_trip_shows_an_overlay_until_the_arm_is_back_in_range(robot):
    view = HeadlessView(robot)
    robot.observers.append(view)
    robot.push(2, [30.0], 2.0)  # the elbow at 180 deg turns on at 30 deg/s past its 190 deg limit
    robot.start()
    with pytest.raises(LimitSwitchError) as trip:
        robot.finish()
    assert view.overlay_text.startswith(trip.value.message)
    assert "joint 2" in view.overlay_text and "upper limit" in view.overlay_text
    robot.push(1, [10.0], 1.0)  # still tripped: nothing moved the elbow back
    assert view.overlay_text
    robot.set_pose([0.0, 180.0])
    assert view.overlay_text == ""
    assert view.overlays == [view.overlays[0], ""]
