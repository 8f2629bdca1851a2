"""The meshcat window and the widget: packing, batching, and replay to a view opened later."""

from __future__ import annotations

import gzip

import meshcat
import meshcat.geometry as g
import numpy as np
import umsgpack

from jointlang_kernel.viewer import ArmViewWidget, HeadlessView, WidgetView
from jointlang_kernel.viewer.scene import ROOT, frame_path
from jointlang_kernel.viewer.widget import meshcat_bundle
from jointlang_kernel.viewer.window import MeshcatWindow


def test_commands_are_packed_as_meshcat_packs_them():
    sent = []
    window = MeshcatWindow(sink=sent.append)
    vis = meshcat.Visualizer(window=window)
    vis["box"].set_object(g.Box([1, 2, 3]))
    assert len(sent) == 1 and len(sent[0]) == 1
    lowered = umsgpack.unpackb(sent[0][0])
    assert lowered["type"] == "set_object" and lowered["path"] == "/meshcat/box"
    assert lowered["object"]["geometries"][0]["type"] == "BoxGeometry"


def test_a_batch_is_one_message_and_nested_batches_join_it():
    sent = []
    window = MeshcatWindow(sink=sent.append)
    vis = meshcat.Visualizer(window=window)
    with window.batch():
        vis["a"].set_transform(np.eye(4))
        with window.batch():
            vis["b"].set_transform(np.eye(4))
        vis["c"].set_transform(np.eye(4))
    assert len(sent) == 1 and len(sent[0]) == 3
    assert window.messages_sent == 1
    assert window.bytes_sent == sum(len(p) for p in sent[0])


def test_replay_keeps_only_the_latest_state_per_path():
    window = MeshcatWindow()
    vis = meshcat.Visualizer(window=window)
    vis["a"].set_object(g.Box([1, 1, 1]))
    for x in range(50):
        vis["a"].set_transform(np.eye(4) + _shift(x))
    vis["b"].set_object(g.Sphere(1.0))
    vis["b"].delete()
    replayed = [umsgpack.unpackb(p) for p in window.replay()]
    assert [(c["type"], c["path"]) for c in replayed] == [
        ("set_object", "/meshcat/a"), ("set_transform", "/meshcat/a"), ("delete", "/meshcat/b")]
    assert replayed[1]["matrix"][12] == 49.0


def _shift(x: float) -> np.ndarray:
    m = np.zeros((4, 4))
    m[0, 3] = x
    return m


def test_a_view_opened_after_a_run_gets_the_scene_and_the_current_pose(robot):
    early = HeadlessView(robot)
    robot.observers.append(early)
    robot.set_pose([45.0, -30.0])
    replayed = early.replayed()
    assert any(c["type"] == "set_object" and c["path"] == f"{ROOT}/frame2/hand" for c in replayed)
    last = [c for c in replayed if c["path"] == frame_path(2) and c["type"] == "set_transform"]
    assert len(last) == 1
    np.testing.assert_allclose(np.asarray(last[0]["matrix"]).reshape(4, 4).T, robot.arm.frames([45.0, -30.0])[2],
                               atol=1e-4)


class _RecordingWidget(ArmViewWidget):
    """The widget with its comm replaced by a list (no kernel in unit tests)."""

    def send(self, content, buffers=None):
        self.sent.append((content, list(buffers or [])))


def _widget() -> _RecordingWidget:
    w = _RecordingWidget.__new__(_RecordingWidget)
    w.sent = []
    ArmViewWidget.__init__(w)
    return w


def test_widget_replays_state_to_each_view_that_reports_ready(robot):
    widget = _widget()
    view = WidgetView(robot, widget)
    robot.observers.append(view)
    robot.set_pose([10.0, 10.0])
    widget.sent.clear()
    widget._on_front_end_message(widget, {"type": "ready"}, [])
    assert len(widget.sent) == 1
    content, buffers = widget.sent[0]
    assert content["type"] == "commands" and content["replay"] is True
    assert buffers == widget.window.replay()
    assert content["keys"] == widget.window.replay_keyed()[0]


def test_every_widget_carries_the_compressed_bundle_of_the_installed_package():
    first, second = _widget(), _widget()
    assert gzip.decompress(first._bundle_gz) == meshcat_bundle()
    assert second._bundle_gz == first._bundle_gz
    assert b"MeshCat" in meshcat_bundle()[:2000]
    assert len(first._bundle_gz) < len(meshcat_bundle()) / 3


def test_each_command_travels_with_the_state_key_the_browser_keeps(robot):
    widget = _widget()
    view = WidgetView(robot, widget)
    robot.observers.append(view)
    widget.sent.clear()
    robot.set_pose([10.0, 10.0])
    content, buffers = widget.sent[-1]
    assert content["type"] == "commands" and len(content["keys"]) == len(buffers)
    assert ["set_transform", frame_path(2), ""] in content["keys"]
    view.clear_trace()
    content, _ = widget.sent[-1]
    assert content["keys"] == [["delete", f"{ROOT}/trace", ""]]


def test_widget_overlay_follows_the_limit_message(robot):
    widget = _widget()
    view = WidgetView(robot, widget)
    view.set_overlay("joint 1 hit its lower limit at t = 2 s")
    assert widget.overlay == "joint 1 hit its lower limit at t = 2 s"


def test_widget_front_end_sources_ship_with_the_package():
    esm = str(ArmViewWidget._esm)
    assert "handle_command_bytearray" in esm and "new MeshCat.Viewer" in esm
    assert "export default" in esm


def test_the_compressed_bundle_is_kept_per_user_and_made_again_when_damaged_or_not_writable(tmp_path, monkeypatch):
    from jointlang_kernel.viewer.widget import meshcat_bundle_gzip

    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path))
    meshcat_bundle_gzip.cache_clear()
    try:
        first = meshcat_bundle_gzip()
        assert gzip.decompress(first) == meshcat_bundle()  # checked by Python's own gzip, not ours
        (kept,) = (tmp_path / "jointlang").glob("meshcat-*.js.gz")
        assert kept.read_bytes() == first and not list((tmp_path / "jointlang").glob(".*"))  # no temporary left
        assert f"-{len(meshcat_bundle())}-" in kept.name
        kept.write_bytes(first[: len(first) // 2])  # a damaged copy is not served
        meshcat_bundle_gzip.cache_clear()
        assert meshcat_bundle_gzip() == first and kept.read_bytes() == first
        blocked = tmp_path / "file"
        blocked.write_text("not a directory")
        monkeypatch.setenv("XDG_CACHE_HOME", str(blocked))
        meshcat_bundle_gzip.cache_clear()
        assert meshcat_bundle_gzip() == first
    finally:
        meshcat_bundle_gzip.cache_clear()
