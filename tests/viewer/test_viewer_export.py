"""``%export html``: one self-contained page with the viewer bundle, the scene and the run's animation."""

from __future__ import annotations

import base64
import copy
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

from stored_views import stored_svg
from viewer_helpers import move


def _session(robot, tmp_path):
    return SimpleNamespace(robot=robot, workdir=tmp_path)


def _data(text: str) -> dict:
    raw = re.search(r"<script type='application/json' class='jointlang-replay-data'>(.*?)</script>", text, re.S).group(1)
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
    assert '<script type="text/plain" class="meshcat-licenses">' in text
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
    with pytest.raises(JointLangError, match="cannot write .file/inside.html.: .file. is a file"):
        export_html(_session(robot, tmp_path), "file/inside.html")


def test_a_run_of_another_arm_is_not_replayed_on_this_one(tmp_path):
    robot = _ran(Robot("two_link_planar"))
    robot.load_arm("pen_arm")
    robot.recording = _ran(Robot("two_link_planar")).recording  # a recording left from the other arm
    with pytest.raises(JointLangError, match="recorded with the arm 'two_link_planar'"):
        export_html(_session(robot, tmp_path), "demo.html")


# -- stored views: what a saved notebook keeps of each %view and %dh -------------------------------

STORED_CELLS = [
    "%arm two_link_planar\n%view",
    "Trace(1);\nmatrix c1 = [0; 60; -20];\nmatrix c2 = [0; -120; 40];\n"
    "PushJointPoly(1, c1, 3);\nPushJointPoly(2, c2, 3);\nStartTimer();",
    "%dh",
    "%view",
    "matrix c = [0; -40; 13.3333];\nPushJointPoly(1, c, 2);\nStartTimer();",
]


@pytest.fixture(scope="module")
def stored_notebook(tmp_path_factory):
    """The cells above run by a real jointlang kernel (nbclient), saved and read back with nbformat."""
    import nbformat
    from nbclient import NotebookClient

    folder = tmp_path_factory.mktemp("stored")
    nb = nbformat.v4.new_notebook()
    nb.metadata["kernelspec"] = {"name": "jointlang", "display_name": "JointLang", "language": "jointlang"}
    nb.cells = [nbformat.v4.new_code_cell(src) for src in STORED_CELLS]
    # JupyterLab saves no widget state unless told to; neither does this client
    NotebookClient(nb, kernel_name="jointlang", timeout=120, store_widget_state=False,
                   resources={"metadata": {"path": str(folder)}}).execute()
    path = folder / "stored.ipynb"
    nbformat.write(nb, path)
    return path, nbformat.read(path, as_version=4)


def _stored_views(nb) -> list[dict]:
    from jointlang_kernel.viewer.publish import REPLAY_MIME

    return [o for cell in nb.cells for o in cell.outputs if REPLAY_MIME in o.get("data", {})]


@pytest.mark.slow
@pytest.mark.notebooks
def test_every_view_stores_a_picture_of_the_end_of_its_run_and_a_caption(stored_notebook):
    """No widget view in a stored view: JupyterLab would prefer it and show "model not found"."""
    from jointlang_kernel.viewer.publish import REPLAY_MIME, WIDGET_VIEW_MIME

    _, nb = stored_notebook
    views = _stored_views(nb)
    assert len(views) == 2
    for output in views:
        data = output["data"]
        assert set(data) == {"text/html", "text/plain", REPLAY_MIME}
        assert WIDGET_VIEW_MIME not in data
        svg = stored_svg(data)
        assert svg.startswith('<svg xmlns="http://www.w3.org/2000/svg"') and "\n" not in data["text/plain"]
        assert data["text/html"].startswith('<figure class="jointlang-stored-view"')
        picture = base64.b64encode(svg.encode("utf-8")).decode("ascii")
        assert f'<img src="data:image/svg+xml;base64,{picture}"' in data["text/html"]
    # both views are live and were replaced at the end of the last run (2 s of the program, then rest)
    first, second = (o["data"] for o in views)
    assert first == second
    assert re.search(r"two_link_planar: end of the last run \(t = 2\.\d\d s\), hand at", first["text/plain"])
    assert 2.0 <= first[REPLAY_MIME]["duration"] < 3.0 and first[REPLAY_MIME]["animation"]


@pytest.mark.slow
@pytest.mark.notebooks
def test_a_view_a_newer_one_took_over_keeps_the_end_of_its_own_last_run(tmp_path):
    """Four %view cells: the first is detached by the fourth and keeps the 3 s run it showed."""
    import nbformat
    from nbclient import NotebookClient

    run = STORED_CELLS[1]
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(src) for src in ["%view", run, "%view", "%view", "%view",
                                                               STORED_CELLS[4]]]
    NotebookClient(nb, kernel_name="jointlang", timeout=120, store_widget_state=False,
                   resources={"metadata": {"path": str(tmp_path)}}).execute()
    first, *_, last = _stored_views(nb)
    assert re.search(r"end of the last run \(t = 3\.\d\d s\)", first["data"]["text/plain"])
    assert re.search(r"end of the last run \(t = 2\.\d\d s\)", last["data"]["text/plain"])


@pytest.mark.slow
@pytest.mark.notebooks
def test_no_stored_output_shows_python_object_text_and_dh_keeps_its_table(stored_notebook):
    _, nb = stored_notebook
    texts = [str(o.get("data", {}).get("text/plain", "")) + str(o.get("text", ""))
             for cell in nb.cells for o in cell.outputs]
    assert texts and not [t for t in texts if "object at 0x" in t or "children=(" in t]
    dh = [o["data"] for o in nb.cells[2].outputs if "text/html" in o.get("data", {})]
    assert len(dh) == 1 and "<table class='jointlang-dh-table'>" in dh[0]["text/html"]
    assert dh[0]["text/html"].count("<tr>") == 3  # header + two joints


def test_the_stored_view_shows_its_svg_as_the_image_of_its_html_and_the_same_bytes_twice(robot):
    import xml.etree.ElementTree as ET

    from jointlang_kernel.viewer.picture import picture_svg
    from jointlang_kernel.viewer.publish import stored_view_bundle

    home = stored_svg(stored_view_bundle(robot))
    _ran(robot)
    bundle = stored_view_bundle(robot)
    svg = stored_svg(bundle)
    assert svg != home
    shown = re.search(r'<img src="data:image/svg\+xml;base64,([A-Za-z0-9+/=]+)"', bundle["text/html"]).group(1)
    assert base64.b64decode(shown).decode("utf-8") == svg
    root = ET.fromstring(svg)
    dots = [c for g in root.iter("{http://www.w3.org/2000/svg}g") if g.get("class") == "trace" for c in g]
    assert len(dots) == int(robot.recording.traced.sum()) > 10
    assert picture_svg(robot.arm, robot.q, robot.recording) == svg   # drawn again: the same bytes


@pytest.mark.slow
@pytest.mark.notebooks
def test_plain_nbconvert_html_shows_the_pictures_and_the_table(stored_notebook, tmp_path):
    import subprocess
    import sys

    path, _ = stored_notebook
    out = tmp_path / "plain.html"
    subprocess.run([sys.executable, "-m", "jupyter", "nbconvert", "--to", "html", str(path), "--output",
                    str(out)], check=True, capture_output=True)
    text = out.read_text(encoding="utf-8")
    assert len(re.findall(r'<img[^>]+src="data:image/svg\+xml;base64,', text)) == 2
    assert "jointlang-dh-table" in text
    assert "object at 0x" not in text and "HBox(" not in text


def _lecture_page(path, out) -> str:
    import subprocess
    import sys

    from jointlang_kernel.viewer.lecture import ReplayHTMLExporter

    exporter = f"{ReplayHTMLExporter.__module__}.{ReplayHTMLExporter.__name__}"
    subprocess.run([sys.executable, "-m", "jupyter", "nbconvert", "--to", exporter, str(path), "--output", str(out)],
                   check=True, capture_output=True)
    return out.read_text(encoding="utf-8")


@pytest.mark.slow
@pytest.mark.notebooks
def test_lecture_page_embeds_the_bundle_once_and_a_player_per_view(stored_notebook, tmp_path):
    path, _ = stored_notebook
    text = _lecture_page(path, tmp_path / "lecture.html")
    assert text.count(meshcat_bundle().decode("utf-8")[:4000]) == 1
    assert len(re.findall(r"<div class=.jointlang-replay.>", text)) == 2
    assert "jointlang-dh-table" in text
    assert not re.search(r"<script[^>]+src=", text)


@pytest.mark.parametrize("name, exporter", [("jointlang_html", "ReplayHTMLExporter"),
                                            ("jointlang_slides", "ReplaySlidesExporter")])
def test_lecture_exporters_are_registered_under_their_nbconvert_names(name, exporter):
    import tomllib
    from pathlib import Path

    from jointlang_kernel.viewer import lecture

    project = tomllib.loads((Path(__file__).resolve().parents[2] / "pyproject.toml").read_text())
    target = project["project"]["entry-points"]["nbconvert.exporters"][name]
    module, cls = target.split(":")
    assert (module, cls) == (lecture.__name__, exporter) and hasattr(lecture, cls)


def _fetches(text: str) -> list[str]:
    """Every src/href/@import/url() of the page that names a place on the network."""
    return re.findall(r"""(?:\bsrc|\bhref)\s*=\s*["']?(?:https?:)?//[^"' >]+|@import\s+url\([^)]*\)|"""
                      r"""url\(\s*["']?(?:https?:)?//[^)]*\)""", text)


def test_lecture_page_is_named_beside_the_plain_page_not_over_it(stored_notebook, tmp_path):
    import shutil
    import subprocess
    import sys

    from jointlang_kernel.viewer.lecture import ReplayHTMLExporter

    path, _ = stored_notebook
    notebook = tmp_path / "03_simple_trajectory.ipynb"
    shutil.copy(path, notebook)
    exporter = f"{ReplayHTMLExporter.__module__}.{ReplayHTMLExporter.__name__}"
    for to in (exporter, "html"):
        subprocess.run([sys.executable, "-m", "jupyter", "nbconvert", "--to", to, notebook.name],
                       cwd=tmp_path, check=True, capture_output=True)
    replay = (tmp_path / "03_simple_trajectory.replay.html").read_text(encoding="utf-8")
    plain = (tmp_path / "03_simple_trajectory.html").read_text(encoding="utf-8")
    assert "jointlang-replay-data" in replay and "jointlang-replay-data" not in plain


MATH_CELL = r"The cubic $\Theta(t) = c_0 + c_1 t + c_2 t^2 + c_3 t^3$ solves $$A c = b.$$"


def _with_math(nb):
    import nbformat

    nb = copy.deepcopy(nb)
    nb.cells.insert(0, nbformat.v4.new_markdown_cell(MATH_CELL))
    return nb


def test_lecture_page_typesets_math_with_katex_inlined_once_and_drops_the_live_panel_line(stored_notebook):
    from jointlang_kernel.viewer.lecture import ReplayHTMLExporter, math_scripts

    _, nb = stored_notebook
    body, _ = ReplayHTMLExporter().from_notebook_node(_with_math(nb))
    assert body.count(math_scripts()) == 1 and body.count('class="katex-license"') == 1
    assert "renderMathInElement" in body and "data:font/woff2;base64," in body
    assert "run the cell" not in body and "3D view of the arm" not in body   # the live panel's output is left out
    assert len(re.findall(r"<div class=.jointlang-replay.>", body)) == 2
    assert _fetches(body) == [] and "sourceMappingURL" not in body
    plain, _ = ReplayHTMLExporter().from_notebook_node(nb)
    assert "renderMathInElement" not in plain   # no math, no KaTeX


def test_slides_inline_reveal_and_replay_every_view_with_a_slide_per_heading(stored_notebook):
    import nbformat

    from jointlang_kernel.viewer.lecture import ReplaySlidesExporter, math_scripts, reveal_resources

    _, nb = stored_notebook
    nb = _with_math(nb)
    nb.cells.insert(2, nbformat.v4.new_markdown_cell("## The second run"))
    body, _ = ReplaySlidesExporter().from_notebook_node(nb)
    assert ReplaySlidesExporter().file_extension == ".slides.html"
    assert body.count(reveal_resources()["reveal_js"][-3000:]) == 1 and "Reveal.initialize" in body
    assert body.count(math_scripts()) == 1
    assert len(re.findall(r"<div class=.jointlang-replay.>", body)) == 2
    assert body.count("<section") == 2 * 2   # two slides (the first cell, the heading), each one subslide
    assert _fetches(body) == [] and "require.min.js" not in body and "unpkg.com" not in body and "MathJax" not in body


def _site_notebooks(stored_notebook, folder):
    import shutil

    import nbformat

    path, nb = stored_notebook
    folder.mkdir()
    shutil.copy(path, folder / "03_runs.ipynb")
    intro = nbformat.v4.new_notebook()
    intro.cells = [nbformat.v4.new_markdown_cell("# 1. <b>Joints</b> & frames\n\n" + MATH_CELL)]
    nbformat.write(intro, folder / "01_intro.ipynb")
    return folder


def test_the_course_site_indexes_every_notebook_page_and_its_slides(stored_notebook, tmp_path):
    import html.parser
    import subprocess
    import sys

    folder = _site_notebooks(stored_notebook, tmp_path / "course")
    out = tmp_path / "site"
    done = subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", "site", str(folder), "--out", str(out)],
                          capture_output=True, text=True)
    assert done.returncode == 0, done.stderr
    index = (out / "index.html").read_text(encoding="utf-8")

    class Links(html.parser.HTMLParser):
        links: list[tuple[str, str]] = []
        href = None

        def handle_starttag(self, tag, attrs):
            if tag == "a":
                self.href = dict(attrs)["href"]

        def handle_data(self, data):
            if self.href:
                self.links.append((self.href, data))
                self.href = None

    parser = Links()
    parser.feed(index)
    assert parser.links == [("01_intro.replay.html", "1. <b>Joints</b> & frames"), ("01_intro.slides.html", "slides"),
                            ("03_runs.replay.html", "03_runs"), ("03_runs.slides.html", "slides")]
    for href, _ in parser.links:
        page = (out / href).read_text(encoding="utf-8")
        assert _fetches(page) == []
    assert "<b>Joints" not in index and "&lt;b&gt;Joints&lt;/b&gt; &amp; frames" in index
    assert len(re.findall(r"<div class=.jointlang-replay.>", (out / "03_runs.replay.html").read_text(encoding="utf-8"))) == 2


def test_a_site_of_something_that_is_no_notebook_is_a_clear_error(tmp_path):
    import subprocess
    import sys

    (tmp_path / "notes.txt").write_text("not a notebook")
    done = subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", "site", str(tmp_path / "notes.txt"),
                           "--out", str(tmp_path / "site")], capture_output=True, text=True)
    assert done.returncode == 1 and "Traceback" not in done.stderr
    assert "notes.txt' is neither a notebook (.ipynb) nor a folder of notebooks" in done.stderr
    assert not (tmp_path / "site").exists()


# -- the table: objects, obstacles, the camera and the held object's motion ------------------------

PICK = ('int box = PlaceBox(45, 0, 4, 4, 4, 0, "red"); int wall = PlaceObstacle(0, -30, 10, 5, 8, 0);'
        "SetJointAngle(3, 21); Grip(1);"                       # the hand on the box's top: gripped
        "PushJointPoly(3, [0; -15; 7.5], 2); PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer();")  # up 10, turn 45


def _picked(tmp_path):
    from jointlang_kernel.session import Session

    session = Session("scara_gripper", workdir=tmp_path, warn=lambda text: None)
    session.execute(PICK)
    return session


def test_the_page_draws_the_table_objects_obstacles_and_camera_and_carries_the_held_box(tmp_path):
    from jointlang_kernel.viewer.scene import path_of

    session = _picked(tmp_path)
    data = _data(export_html(session, "pick.html").read_text(encoding="utf-8"))
    commands = [decode(base64.b64decode(c)) for c in data["commands"]]
    objects = {c["path"]: c["object"] for c in commands if c["type"] == "set_object"}
    for part in ("table", "camera", "thing1/solid", "thing2/solid"):
        assert path_of("workspace", *part.split("/")) in objects, part
    box = objects[path_of("workspace", "thing1", "solid")]
    assert box["materials"][0]["color"] == (220 << 16) | (40 << 8) | 40
    wall = objects[path_of("workspace", "thing2", "solid")]["geometries"][0]
    assert (wall["width"], wall["height"], wall["depth"]) == (10, 5, 8)

    animation = umsgpack.unpackb(base64.b64decode(data["animation"]))
    clips = {a["path"]: a["clip"] for a in animation["animations"]}
    assert path_of("workspace", "thing2") not in clips  # the obstacle stands still
    tracks = {t["name"]: t["keys"] for t in clips[path_of("workspace", "thing1")]["tracks"]}
    rec = session.robot.recording
    assert len(tracks[".position"]) == len(rec)
    # the box's centre: on the table at the start, 10 up and a quarter-circle's half on at the end
    assert tracks[".position"][0]["value"] == pytest.approx([45.0, 0.0, 2.0])
    x, y, z = session.robot.workspace.things[0].position
    assert tracks[".position"][-1]["value"] == pytest.approx([x, y, z + 2.0])
    assert (x, y, z) == pytest.approx((45 * np.cos(np.radians(45)), 45 * np.sin(np.radians(45)), 10.0), abs=0.3)
    assert tracks[".position"][-1]["time"] == pytest.approx((rec.t[-1] - rec.t[0]) * 10)
    # it turns with the hand: a rotation of the thing's yaw about z
    yaw = np.radians(session.robot.workspace.things[0].yaw)
    assert tracks[".quaternion"][-1]["value"] == pytest.approx([0.0, 0.0, np.sin(yaw / 2), np.cos(yaw / 2)])


def test_an_object_placed_during_the_run_appears_in_the_page_when_it_was_placed(tmp_path):
    from jointlang_kernel.session import Session
    from jointlang_kernel.viewer.scene import path_of

    session = Session("scara_gripper", workdir=tmp_path, warn=lambda text: None)
    session.execute('PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer(); Wait(1);'
                    'int late = PlaceCylinder(-20, 20, 3, 5, "green");')
    data = _data(export_html(session, "late.html").read_text(encoding="utf-8"))
    animation = umsgpack.unpackb(base64.b64decode(data["animation"]))
    clip = {a["path"]: a["clip"] for a in animation["animations"]}[path_of("workspace", "thing1")]
    visible = next(t["keys"] for t in clip["tracks"] if t["name"] == ".visible")
    assert [k["value"] for k in visible] == [False, True, True]
    assert visible[1]["time"] == pytest.approx(10.0, abs=1.0)  # placed after 1 s, at 10 samples a second


def test_a_table_refilled_after_the_run_is_not_drawn_into_it(tmp_path):
    from jointlang_kernel.viewer.scene import path_of

    session = _picked(tmp_path)
    session.robot.workspace.clear()
    session.execute('int other = PlaceCylinder(-20, 20, 3, 5, "green");')
    data = _data(export_html(session, "refilled.html").read_text(encoding="utf-8"))
    paths = {decode(base64.b64decode(c)).get("path") for c in data["commands"]}
    assert path_of("workspace", "thing1", "solid") not in paths


def test_exporting_a_pick_twice_writes_the_same_bytes(tmp_path):
    session = _picked(tmp_path)
    assert export_html(session, "a.html").read_bytes() == export_html(session, "b.html").read_bytes()


def test_without_a_run_the_page_shows_the_table_as_it_is(tmp_path):
    from jointlang_kernel.session import Session
    from jointlang_kernel.viewer.scene import path_of

    session = Session("scara_gripper", workdir=tmp_path, warn=lambda text: None)
    session.execute('int box = PlaceBox(30, 10, 6, 4, 4, 30, "red");')
    data = _data(export_html(session, "table.html").read_text(encoding="utf-8"))
    commands = [decode(base64.b64decode(c)) for c in data["commands"]]
    assert data["animation"] is None
    (shown,) = [c for c in commands if c["type"] == "set_transform" and c["path"] == path_of("workspace", "thing1")]
    np.testing.assert_allclose(np.asarray(shown["matrix"], dtype=float).reshape(4, 4).T[:3, 3], [30, 10, 2], atol=1e-5)
