"""``%export html FILE``: one self-contained HTML page that replays the last run offline.

The page inlines meshcat's viewer bundle, the scene (the same packed commands
the live view receives: the arm and, once something is on the table, the table,
objects, obstacles and the camera's field of view), the run as a meshcat
animation of the frame transforms and of every object that moved (the held one
travels with the hand; trace dots appear as the hand passes them) and a small
player with play/pause and a scrubber.  Nothing is fetched when it is opened: no kernel, no server, no
CDN -- an instructor can publish it as a lecture demo.  The file depends only
on the arm, the recording and the things on the table (uuids are derived from
object paths), so exporting the same run twice writes the same bytes.
"""

from __future__ import annotations

import base64
import json
from pathlib import Path, PurePosixPath

import numpy as np
from meshcat.animation import AnimationClip, AnimationTrack, js_position, js_quaternion

from ..errors import JointLangError
from ..files import output_path, write_file
from ..robot.camera import camera_of
from ..resources import widgets_dir
from .markup import text
from .packing import pack
from .scene import ArmScene, SceneOptions, WorkspaceScene, frame_path, path_of, thing_transform
from .trace import TraceLayer, dot_mask
from .widget import bundle_licenses, meshcat_bundle
from .window import MeshcatWindow

MAX_KEYFRAMES = 4000
MAX_TRACE_CHUNKS = 300  # each dot appears on its own up to this many samples, then in groups


class _Animation:
    """A ``set_animation`` command built from clips keyed by absolute path."""

    def __init__(self, clips: dict[str, AnimationClip]) -> None:
        self.clips = clips

    def lower(self) -> dict:
        return {
            "type": "set_animation",
            "animations": [{"path": p, "clip": c.lower()} for p, c in self.clips.items()],
            "options": {"play": False, "repetitions": 1},
            "path": "",
        }


def _samples(recording) -> np.ndarray:
    """Indices of the samples that become keyframes (all of them, thinned for very long runs)."""
    n = len(recording)
    if n <= MAX_KEYFRAMES:
        return np.arange(n)
    return np.unique(np.linspace(0, n - 1, MAX_KEYFRAMES).round().astype(int))


def recorded_things(workspace, recording) -> list:
    """The things of ``workspace`` that ``recording`` followed (by id, while their kinds agree).

    The recording keeps positions, not shapes: a thing is drawn from the table as it is now, so
    after the table was cleared or refilled (its kinds no longer those recorded) only the
    agreeing first ones are.  Without a run: everything on the table."""
    things = list(workspace.things) if workspace is not None else []
    if recording is None or len(recording) == 0:
        return things
    kinds = list(recording.object_kinds)
    agreeing = []
    for thing, kind in zip(things, kinds):
        if thing.kind() != kind:
            break
        agreeing.append(thing)
    return agreeing[: recording.objects.shape[1]]


def _workspace_commands(arm_scene, workspace, things, positions=None) -> list:
    """The table, ``things`` (where they stand now, or at ``positions``: rows by id, NaN: not
    placed yet) and the camera."""
    scene = WorkspaceScene(arm_scene, _Things(things), camera_of(workspace, arm_scene.arm))
    commands = scene.commands()
    if positions is not None:
        commands += scene.pose_commands(positions)
    return commands


class _Things:
    """The part of a workspace :class:`WorkspaceScene` draws: its things."""

    def __init__(self, things) -> None:
        self.things = things


def _thing_clips(things, recording, keys, fps: float, t0: float) -> dict[str, AnimationClip]:
    """A clip per thing that moves (or is placed) during the run: its position and turn per
    keyframe, and, for one placed during the run, hidden until then."""
    clips: dict[str, AnimationClip] = {}
    objects = recording.objects
    end = (float(recording.t[-1]) - t0) * fps
    for index, thing in enumerate(things):
        rows = objects[keys, index]
        placed = np.isfinite(rows).all(axis=1)
        if not placed.any():
            continue
        shown = rows[placed]
        if placed.all() and np.ptp(shown, axis=0).max() == 0.0:
            continue  # it stands still: its transform in the scene is enough
        clip = AnimationClip(fps=fps)
        position = AnimationTrack("position", "vector3")
        quaternion = AnimationTrack("quaternion", "quaternion")
        for k, row in zip(keys[placed], shown):
            frame = (float(recording.t[k]) - t0) * fps
            m = thing_transform(row[:3], float(row[3]), thing.height)
            position.frames.append(frame)
            position.values.append([float(x) for x in js_position(m)])
            quaternion.frames.append(frame)
            quaternion.values.append([float(x) for x in js_quaternion(m)])
        clip.tracks = {"position": position, "quaternion": quaternion}
        if not placed[0]:
            appear = (float(recording.t[keys[placed][0]]) - t0) * fps
            visible = AnimationTrack("visible", "boolean")
            visible.frames, visible.values = [0.0, appear, max(end, appear)], [False, True, True]
            clip.tracks["visible"] = visible
        clips[path_of("workspace", f"thing{thing.id}")] = clip
    return clips


def scene_commands(arm, recording, *, axes: bool = False,
                   workspace=None) -> tuple[list[bytes], bytes | None, float, float]:
    """(packed scene commands, packed animation or None, duration, dt) for the page; with a
    ``workspace`` that has things, they are drawn and animated too."""
    scene = ArmScene(arm, SceneOptions(axes=axes))
    window = MeshcatWindow()
    packed: list[bytes] = []
    window.sink = packed.extend
    for command in scene.commands():
        window.send(command)
    things = recorded_things(workspace, recording)
    if recording is None or len(recording) == 0:
        for command in scene.pose_commands(arm.home()):
            window.send(command)
        if things:
            for command in _workspace_commands(scene, workspace, things):
                window.send(command)
        return packed, None, 0.0, arm.dt
    for command in scene.pose_commands(recording.pos[0]):
        window.send(command)
    if things:
        first = np.full((len(things), 4), np.nan)
        for index in range(len(things)):
            placed = np.flatnonzero(np.isfinite(recording.objects[:, index]).all(axis=1))
            if len(placed):
                first[index] = recording.objects[placed[0], index]
        for command in _workspace_commands(scene, workspace, things, first):
            window.send(command)

    dt = float(recording.dt)
    fps = 1.0 / dt
    t0 = float(recording.t[0])
    keys = _samples(recording)
    frames = arm.frames_batch(recording.pos[keys])
    clips: dict[str, AnimationClip] = {}
    for i in range(1, arm.n + 1):
        clip = AnimationClip(fps=fps)
        position = AnimationTrack("position", "vector3")
        quaternion = AnimationTrack("quaternion", "quaternion")
        for k, m in zip(keys, frames[:, i]):
            frame = (float(recording.t[k]) - t0) * fps
            position.frames.append(frame)
            position.values.append([float(x) for x in js_position(m)])
            quaternion.frames.append(frame)
            quaternion.values.append([float(x) for x in js_quaternion(m)])
        clip.tracks = {"position": position, "quaternion": quaternion}
        clips[frame_path(i)] = clip
    if things:
        clips.update(_thing_clips(things, recording, keys, fps, t0))

    end = (float(recording.t[-1]) - t0) * fps
    trace = TraceLayer(scene)
    chunk = max(1, -(-len(recording) // MAX_TRACE_CHUNKS))
    for start in range(0, len(recording), chunk):
        stop = min(start + chunk, len(recording))
        mask = dot_mask(recording, start, stop)
        if not mask.any():
            continue
        commands = trace.chunk_commands(recording.hand[start:stop][mask])
        for command in commands:
            window.send(command)
            first = start + int(np.flatnonzero(mask)[0])
            appear = (float(recording.t[first]) - t0) * fps
            clip = AnimationClip(fps=fps)
            visible = AnimationTrack("visible", "boolean")
            # every clip spans the whole run, so all of them end (and clamp) together
            if appear > 0:
                visible.frames, visible.values = [0.0, appear, max(end, appear)], [False, True, True]
            else:
                visible.frames, visible.values = [0.0, max(end, 1e-9)], [True, True]
            clip.tracks = {"visible": visible}
            clips[command.path] = clip

    animation = pack(_Animation(clips).lower())
    return packed, animation, float(recording.t[-1]) - t0, dt


PLAYER_CSS = """
.jointlang-replay { margin: 4px 0; border-radius: 4px; overflow: hidden; background: #10142a; color: #eee;
  font: 14px system-ui, sans-serif; }
.jointlang-replay-bar { display: flex; gap: 12px; align-items: center; padding: 8px 12px; background: #1d2340; }
.jointlang-replay-bar button { min-width: 5em; }
.jointlang-scrub { flex: 1; }
.jointlang-replay-box { position: relative; height: 420px; }
.jointlang-replay-pane { width: 100%; height: 100%; overflow: hidden; }
"""


def _json_for_script(data) -> str:
    """JSON that no text inside it can end or turn the ``<script>`` holding it: every ``<`` escaped."""
    return json.dumps(data, separators=(",", ":")).replace("<", "\\u003c")


def replay_payload(arm, recording, *, axes: bool = False, workspace=None) -> dict:
    """What a player needs to replay a run: the packed scene and its animation (base64), times."""
    commands, animation, duration, dt = scene_commands(arm, recording, axes=axes, workspace=workspace)
    return {
        "arm": arm.name,
        "dt": dt,
        "duration": duration,
        "commands": [base64.b64encode(c).decode("ascii") for c in commands],
        "animation": base64.b64encode(animation).decode("ascii") if animation else None,
    }


def player_markup(data: dict, caption: str) -> str:
    """One replay player (bar, 3D pane and its data); ``player.js`` brings every one on a page to life."""
    return (
        "<div class='jointlang-replay'>"
        "<div class='jointlang-replay-bar'>"
        "<button class='jointlang-play' type='button'>Play</button>"
        "<input class='jointlang-scrub' type='range' min='0' max='0' step='0.01' value='0' aria-label='time'>"
        "<span class='jointlang-time'>t = 0.00 s</span>"
        f"<span class='jointlang-caption'>{text(caption)}</span>"
        "</div>"
        "<div class='jointlang-replay-box'><div class='jointlang-replay-pane'></div></div>"
        f"<script type='application/json' class='jointlang-replay-data'>{_json_for_script(data)}</script>"
        "</div>"
    )


def player_scripts() -> str:
    """meshcat's bundle (with its licenses), the player's style and script: once per page."""
    bundle = meshcat_bundle().decode("utf-8")
    licenses = bundle_licenses().replace("</", "<\\/")
    player = (widgets_dir() / "player.js").read_text(encoding="utf-8")
    return (
        f"<style>{PLAYER_CSS}</style>\n"
        f"<script>\n{bundle}\n</script>\n"
        f"<script type=\"text/plain\" class=\"meshcat-licenses\">\n{licenses}\n</script>\n"
        f"<script>\n{player}\n</script>\n"
    )


def run_caption(arm, recording) -> str:
    if recording is not None and len(recording):
        return f"{arm.name}: {float(recording.t[-1] - recording.t[0]):.2f} s, {len(recording)} samples"
    return f"{arm.name}: no run recorded yet (the arm at home)"


def page(arm, recording, *, axes: bool = False, workspace=None) -> str:
    """The HTML text of the replay page."""
    title = f"JointLang replay: {arm.name}"
    player = player_markup(replay_payload(arm, recording, axes=axes, workspace=workspace),
                           run_caption(arm, recording))
    return f"""<!DOCTYPE html>
<html lang="en">
<head>
<meta charset="utf-8">
<meta name="generator" content="JointLang">
<title>{text(title)}</title>
<style>
  html, body {{ margin: 0; height: 100%; background: #10142a; }}
  .jointlang-replay {{ height: 100%; margin: 0; border-radius: 0; }}
  .jointlang-replay-box {{ height: calc(100% - 44px); }}
</style>
</head>
<body>
{player}
{player_scripts()}
</body>
</html>
"""


def export_html(session, path) -> Path:
    """Write the replay page of the session's last run to ``path`` inside its working directory
    (by the write rule of ``jointlang_kernel.files``: no path outside it, no symbolic link, atomic)."""
    workdir = session.workdir
    output_path(path, workdir, "%export html")
    if PurePosixPath(str(path)).suffix.lower() not in (".html", ".htm"):
        raise JointLangError(
            f"'{path}' does not end in .html",
            hint="name the page like 'demo.html'",
        )
    robot = session.robot
    recording = robot.recording
    if recording is not None and len(recording) and (
        recording.arm_name != robot.arm.name or recording.n_joints != robot.arm.n
    ):
        raise JointLangError(
            f"the last run was recorded with the arm '{recording.arm_name}', not '{robot.arm.name}'",
            hint="run the program again on this arm, then export",
        )
    text = page(robot.arm, recording, axes=False, workspace=robot.workspace)
    return write_file(path, text, workdir, what="%export html", make_folders=True)
