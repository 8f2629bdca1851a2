"""A view of the arm: a robot observer that turns what the robot does into meshcat commands.

The same :class:`ArmView` drives the notebook widget and the headless stand-in
used in tests; only the window's sink and the overlay differ.  It builds the
scene when the arm changes, sends transforms only when the pose changes, streams
live runs frame by frame (see :mod:`.stream`), draws the trace (a fresh one for each
run unless ``robot.keep_traces``: ``%trace keep``), and shows the
limit-switch message over the arm until the arm is moved back into its range.
"""

from __future__ import annotations

from jointlang_kernel.robot.camera import camera_of
from jointlang_kernel.robot.events import RobotObserver

from .scene import ArmScene, Delete, SceneOptions, WorkspaceScene, path_of
from .stream import FrameClock, StreamStats
from .trace import TraceLayer, dot_mask
from .window import MeshcatWindow, decode

# Trace dots travel at most this often (simulated seconds): a chunk object costs ~700 bytes
# of meshcat metadata however few dots it holds, so sending one with every frame would
# quadruple the bytes of a traced run.
TRACE_FLUSH_INTERVAL = 0.25


class ArmView(RobotObserver):
    """A robot observer drawing the robot's arm through a :class:`MeshcatWindow`."""

    def __init__(self, robot, window: MeshcatWindow, *, axes: bool = False) -> None:
        self.robot = robot
        self.window = window
        self.options = SceneOptions(axes=axes)
        self.scene = ArmScene(robot.arm, self.options)
        self.trace = TraceLayer(self.scene)
        self.overlay_text = ""
        self.stats = StreamStats()
        self.last_stats: StreamStats | None = None
        self._clock: FrameClock | None = None
        self._dots_sent = 0
        self._dots_time = 0.0
        self._running = False
        self._trace_on = robot.trace
        self._clear_pending = False
        self.frame_listeners: list = []  # called with (q, t) for every frame of a live run
        self.rebuild()

    # -- drawing ---------------------------------------------------------------------
    def rebuild(self) -> None:
        """Build the scene for the robot's current arm and show its current pose."""
        self.scene = ArmScene(self.robot.arm, self.options)
        self.trace = TraceLayer(self.scene)
        self._dots_sent = 0
        self.window.clear()
        with self.window.batch():
            for command in self.scene.commands():
                self.window.send(command)
            self._send_workspace()
            self._send_pose(self.robot.q)

    def show_pose(self, q) -> None:
        """Put the drawn arm in pose ``q`` (transforms only)."""
        with self.window.batch():
            self._send_pose(q)

    def show_sample(self, k: int) -> None:
        """Show sample ``k`` of the last recording (replay and scrubbing), not moving the robot."""
        rec = self.robot.recording
        if rec is None or len(rec) == 0:
            return
        k = int(min(max(k, 0), len(rec) - 1))
        self.show_pose(rec.pos[k])
        self._send_things(rec, k)

    def _workspace_scene(self) -> WorkspaceScene:
        workspace = self.robot.workspace
        return WorkspaceScene(self.scene, workspace, camera_of(workspace, self.robot.arm))

    def _send_workspace(self, *, cleared: bool = False) -> None:
        """The table, things and camera, drawn only once something is on the table (an arm
        without a workspace keeps its plain scene); ``cleared``: remove them when nothing is."""
        scene = self._workspace_scene()
        if scene.workspace.things:
            for command in scene.commands():
                self.window.send(command)
        elif cleared:
            self.window.send(Delete(path_of("workspace")))

    def _send_things(self, rec=None, k: int | None = None, *, only: int = 0) -> None:
        """The things' transforms (``only``: that id's alone): at sample k of ``rec``, or where they are now."""
        scene = self._workspace_scene()
        if not scene.workspace.things:
            return
        if rec is not None and k is not None and rec.objects.shape[1]:
            positions = rec.objects[k]
        else:
            positions = scene.workspace.positions()
        wanted = path_of("workspace", f"thing{only}") if only else None
        with self.window.batch():
            for command in scene.pose_commands(positions):
                if wanted is None or command.path == wanted:
                    self.window.send(command)

    def set_axes(self, visible: bool) -> None:
        self.options = SceneOptions(axes=bool(visible))
        self.scene.options = self.options
        with self.window.batch():
            for command in self.scene.axes_commands(visible):
                self.window.send(command)

    def clear_trace(self) -> None:
        with self.window.batch():
            for command in self.trace.clear_commands():
                self.window.send(command)

    def set_overlay(self, text: str) -> None:
        """Show ``text`` over the arm ('' hides it)."""
        self.overlay_text = text

    def _send_pose(self, q) -> None:
        for command in self.scene.pose_commands(q):
            self.window.send(command)

    def _send_pending_clear(self) -> None:
        if self._clear_pending:
            self._clear_pending = False
            for command in self.trace.clear_commands():
                self.window.send(command)

    def _send_dots(self, rec, stop: int) -> None:
        start = self._dots_sent
        if stop <= start:
            return
        mask = dot_mask(rec, start, stop)
        self._dots_sent = stop
        if mask.any():
            for command in self.trace.chunk_commands(rec.hand[start:stop][mask]):
                self.window.send(command)

    # -- robot observer --------------------------------------------------------------
    def arm_changed(self, robot) -> None:
        self.set_overlay("")
        self.rebuild()

    def scene_changed(self, robot) -> None:
        """Objects placed, a scene loaded, the gripper opened or closed."""
        with self.window.batch():
            self._send_workspace(cleared=True)

    def pose_changed(self, robot) -> None:
        self.show_pose(robot.q)
        held = robot.workspace.held
        if held:
            self._send_things(only=held)
        if self.overlay_text and robot.in_range() and robot.trip is None:
            self.set_overlay("")   # back in range and (after a collision) clear of what it hit

    def trace_changed(self, robot) -> None:
        on = robot.trace
        if on and not self._trace_on and not robot.keep_traces:
            self.clear_trace()
        self._trace_on = on

    def run_started(self, robot) -> None:
        self._running = True
        self.set_overlay("")
        # each run draws a fresh trace unless the student keeps earlier ones; the old dots go
        # with the run's first frame, so the clearing costs no message of its own
        self._clear_pending = self.trace.chunks > 0 and not robot.keep_traces
        self._clock = FrameClock(robot.arm.dt, robot.pace)
        self._dots_sent = 0
        self.stats = StreamStats()
        self._sent_before = (self.window.messages_sent, self.window.bytes_sent)
        rec = robot.recording
        self._dots_time = 0.0
        if rec is not None and len(rec):
            self._clock.start(float(rec.t[0]))
            self._dots_time = float(rec.t[0])

    def ticks(self, robot, start: int, stop: int) -> None:
        """The block of ticks just recorded: a frame at each tick the stream's clock picks."""
        rec = robot.recording
        if self._clock is None:
            return
        held = robot.workspace.held
        for k in self._clock.due_ticks(rec.t, start, stop):
            t = float(rec.t[k])
            with self.window.batch():
                self._send_pending_clear()
                self._send_pose(rec.pos[k])
                if held:
                    self._send_things(rec, k, only=held)
                if t - self._dots_time >= TRACE_FLUSH_INTERVAL - 1e-9:
                    self._dots_time = t
                    self._send_dots(rec, k + 1)
            for listener in self.frame_listeners:
                listener(rec.pos[k], t)

    def run_ended(self, robot) -> None:
        rec = robot.recording
        with self.window.batch():
            self._send_pending_clear()
            self._send_pose(robot.q)
            self._send_things()
            if rec is not None:
                self._send_dots(rec, len(rec))
        if self._running:
            before_m, before_b = self._sent_before
            self.stats = StreamStats(
                messages=self.window.messages_sent - before_m,
                bytes=self.window.bytes_sent - before_b,
                simulated=rec.duration if rec is not None else 0.0,
            )
            self.last_stats = self.stats
        self._running = False
        self._clock = None
        if rec is not None and rec.end_reason == "limit":
            self.set_overlay(limit_message(robot))

    @property
    def running(self) -> bool:
        return self._running


def limit_message(robot) -> str:
    """The sentence shown over the arm after a limit-switch trip."""
    rec = robot.recording
    text = rec.message if rec is not None else ""
    if not text:
        trip = robot.trip
        text = trip.message if trip is not None else "a joint hit its limit switch"
    return text + " \u2014 move the arm back into its range to go on"


class HeadlessView(ArmView):
    """The view without a browser: records every message it was told to send (tests, the CLI)."""

    def __init__(self, robot, *, axes: bool = False) -> None:
        self.messages: list[list[bytes]] = []
        self.overlays: list[str] = []
        super().__init__(robot, MeshcatWindow(sink=self.messages.append), axes=axes)

    def set_overlay(self, text: str) -> None:
        if text != self.overlay_text:
            self.overlays.append(text)
        super().set_overlay(text)

    @property
    def commands(self) -> list[dict]:
        """Every command sent so far, decoded, in order."""
        return [decode(p) for message in self.messages for p in message]

    def replayed(self) -> list[dict]:
        """What a view opened now would be sent, decoded."""
        return [decode(p) for p in self.window.replay()]


class WidgetView(ArmView):
    """The view in a notebook: an :class:`ArmViewWidget` carries the commands over the comm."""

    def __init__(self, robot, widget, *, axes: bool = False) -> None:
        self.widget = widget
        super().__init__(robot, widget.window, axes=axes)

    def set_overlay(self, text: str) -> None:
        super().set_overlay(text)
        self.widget.overlay = text
