"""``%export html``: one self-contained page with the viewer bundle, the scene and the run's animation."""

from __future__ import annotations

import base64
import json
import re
from types import SimpleNamespace

import numpy as np
import pytest
import umsgpack

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.robot.robot import Robot
from jointlang_kernel.viewer import export_html
from jointlang_kernel.viewer.scene import ROOT, frame_path
from jointlang_kernel.viewer.window import decode
from jointlang_kernel.viewer.widget import meshcat_bundle

from viewer_helpers import move


def _session(robot, tmp_path):
    return SimpleNamespace(robot=robot, workdir=tmp_path)


def _data(text: str) -> dict:
    raw = re.search(r'<script type="application/json" id="jointlang-data">(.*?)</script>', text, re.S).group(1)
    return json.loads(raw)


def _ran(robot, seconds=3.0):
    robot.set_trace(True)
    move(robot, [90.0, 0.0], seconds)
    return robot


def test_page_is_written_into_the_working_directory_and_inlines_the_viewer(robot, tmp_path):
    written = export_html(_session(_ran(robot), tmp_path), "demo.html")
    assert written == tmp_path / "demo.html"
    text = written.read_text(encoding="utf-8")
    assert meshcat_bundle().decode("utf-8") in text
    assert "new MeshCat.Viewer" in text


def test_page_keeps_the_license_notices_of_the_inlined_viewer(robot, tmp_path):
    text = export_html(_session(robot, tmp_path), "demo.html").read_text(encoding="utf-8")
    assert '<script type="text/plain" id="meshcat-licenses">' in text
    assert "Copyright (c) 2018 Robin Deits" in text and "Three.js Authors" in text


def test_page_fetches_nothing_from_the_network(robot, tmp_path):
    text = export_html(_session(_ran(robot), tmp_path), "demo.html").read_text(encoding="utf-8")
    assert not re.search(r"<script[^>]+src=", text)
    assert not re.search(r"<link[^>]+href=", text)
    assert not re.search(r"<img[^>]+src=", text)


def test_page_holds_the_scene_and_one_clip_per_moving_frame(robot, tmp_path):
    _ran(robot)
    data = _data(export_html(_session(robot, tmp_path), "demo.html").read_text(encoding="utf-8"))
    commands = [decode(base64.b64decode(c)) for c in data["commands"]]
    assert any(c["path"] == f"{ROOT}/frame2/hand" for c in commands)
    assert data["duration"] == pytest.approx(robot.recording.duration) and data["dt"] == pytest.approx(0.1)
    assert data["duration"] >= 3.0
    animation = umsgpack.unpackb(base64.b64decode(data["animation"]))
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    for i in (1, 2):
        tracks = {t["name"]: t for t in clips[frame_path(i)]["tracks"]}
        assert len(tracks[".position"]["keys"]) == len(robot.recording)
        # keyframe times are sample numbers at fps = 1/dt, i.e. simulated seconds
        assert clips[frame_path(i)]["fps"] == pytest.approx(10.0)
        end = np.array(tracks[".position"]["keys"][-1]["value"])
        np.testing.assert_allclose(end, robot.arm.frames(robot.recording.pos[-1])[i][:3, 3], atol=1e-9)


def test_trace_dots_appear_in_the_page_when_the_hand_passes_them(robot, tmp_path):
    _ran(robot)
    data = _data(export_html(_session(robot, tmp_path), "demo.html").read_text(encoding="utf-8"))
    animation = umsgpack.unpackb(base64.b64decode(data["animation"]))
    trace = [a for a in animation["animations"] if a["path"].startswith(f"{ROOT}/trace/")]
    samples = len(robot.recording)
    assert len(trace) == samples  # a short run: every dot on its own
    keys = [a["clip"]["tracks"][0]["keys"] for a in trace]
    appear = [next(k["time"] for k in ks if k["value"] is True) for ks in keys]
    assert appear == pytest.approx(list(range(samples)))  # dot k appears at sample k
    end = samples - 1
    assert all(ks[-1]["time"] == pytest.approx(end) and ks[-1]["value"] is True for ks in keys)  # shown to the end


def test_a_long_run_groups_its_dots_into_a_bounded_number_of_objects(robot, tmp_path):
    _ran(robot, seconds=120.0)
    data = _data(export_html(_session(robot, tmp_path), "long.html").read_text(encoding="utf-8"))
    animation = umsgpack.unpackb(base64.b64decode(data["animation"]))
    trace = [a for a in animation["animations"] if a["path"].startswith(f"{ROOT}/trace/")]
    assert 200 <= len(trace) <= 300


def test_exporting_the_same_run_twice_writes_the_same_bytes(robot, tmp_path):
    session = _session(_ran(robot), tmp_path)
    first = export_html(session, "a.html").read_bytes()
    second = export_html(session, "b.html").read_bytes()
    assert first == second


def test_without_a_run_the_page_shows_the_arm_at_home(robot, tmp_path):
    data = _data(export_html(_session(robot, tmp_path), "home.html").read_text(encoding="utf-8"))
    assert data["animation"] is None and data["duration"] == 0.0


def test_a_name_without_html_suffix_is_a_student_error(robot, tmp_path):
    with pytest.raises(JointLangError, match="does not end in .html") as err:
        export_html(_session(robot, tmp_path), "demo.txt")
    assert err.value.hint


def test_an_unwritable_place_is_a_student_error_not_a_traceback(robot, tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    with pytest.raises(JointLangError, match="could not write"):
        export_html(_session(robot, tmp_path), "file/inside.html")


def test_a_run_of_another_arm_is_not_replayed_on_this_one(tmp_path):
    robot = _ran(Robot("two_link_planar"))
    robot.load_arm("pen_arm")
    robot.recording = _ran(Robot("two_link_planar")).recording  # a recording left from the other arm
    with pytest.raises(JointLangError, match="recorded with the arm 'two_link_planar'"):
        export_html(_session(robot, tmp_path), "demo.html")
