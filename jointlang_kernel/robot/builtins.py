"""The program interface functions (the paper's Section 2.2.4, plus Wait and the getters),
as language built-ins bound to one Robot and to the program host that runs them.

Joints are numbered from 1.  Angles are in degrees (revolute joints) or the arm's
length unit (prismatic joints); velocities per second.

What is not the robot's business -- when Plot()/ExportM() act, where a run started,
how a warning reaches the student -- belongs to the host (the session), which hands
itself in as a :class:`ProgramHost`; this module never imports the session.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Callable, Protocol

from jointlang_kernel.deferred import numpy as np

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.lang.builtins import Builtin, Param
from jointlang_kernel.lang.limits import check_memory
from jointlang_kernel.lang.types import Type
from jointlang_kernel.robot import vision
from jointlang_kernel.robot.camera import camera_of, gray, picture_now
from jointlang_kernel.robot.controller import EPS
from jointlang_kernel.robot.simulator import ticks_within
from jointlang_kernel.robot.workspace import OBSTACLE_COLOR, color_rgb
from jointlang_kernel.student import student_id, student_seed

if TYPE_CHECKING:  # pragma: no cover
    from jointlang_kernel.robot.robot import Robot


class ProgramHost(Protocol):
    """What the interface built-ins ask of the program's host, beyond the robot."""

    def timer_started(self) -> None: ...             # StartTimer() has just started a run
    def request_plot(self) -> None: ...              # Plot()
    def request_export(self, path: str) -> None: ... # ExportM(path)
    def warn_at_call(self, message: str) -> None: ... # a warning at the built-in call running now
    display: "Callable[[object], None] | None"         # shows a matplotlib figure (ImShow), or None

I, D, S, M, V = Type.INT, Type.DOUBLE, Type.STRING, Type.MATRIX, Type.VOID

DOCS = {
    "PushJointPoly": (
        "Append the velocity polynomial v(tau) = c0 + c1*tau + c2*tau^2 + ... (c is a row or column "
        "vector, lowest order first, tau the seconds since the polynomial started) to the queue of joint "
        "`joint` (numbered from 1), valid for `duration` > 0 seconds. The first polynomial pushed before "
        "StartTimer() starts at t = 0, each next one where the previous one ended; one pushed during a run "
        "starts at the later of that end and now. Between polynomials the motor is asked for velocity 0. "
        "Pushed before StartTimer(), a polynomial of one tick (dt) or less is a warning (the simulator samples "
        "it once at most); pushed during a run, one tick is a feedback step, and only one that falls between "
        "two ticks is a warning. "
        "%queues lists what is queued; a cell that stops with an error before its run starts takes its "
        "polynomials with it."
    ),
    "StartTimer": (
        "Start the run: the clock starts at t = 0 and the simulator moves every joint 10 times per "
        "second (every dt of the arm) towards its polynomial's velocity, limited by the joint's maximum "
        "acceleration. The recording starts with the current pose. Statements after StartTimer() run at once "
        "(at t = 0); the arm moves during Wait() and, when the program ends, the run goes on "
        "until every queue is used up and the arm is at rest, or until the StopTimerAt() time. At the end "
        "a note names each joint the acceleration limit held back, and how far from where its polynomials "
        "lead it ended."
    ),
    "StopTimerAt": (
        "End the run at simulated time t seconds (the first tick at or after t), whether or not the "
        "polynomials are used up. May be called before or after StartTimer(); the last call wins."
    ),
    "Wait": (
        "Pause the program while the arm moves for s seconds of simulated time, rounded up to whole ticks "
        "(0.25 s is 3 ticks of 0.1 s). Needs a running timer. If StopTimerAt() ends the run during the "
        "wait, the wait ends there; a limit-switch trip during the wait stops the program with its message."
    ),
    "GetTime": "The run clock in seconds: 0 before StartTimer(), the time of the last tick during a run, "
                "and the time the last run ended after it.",
    "GetJointAngle": "The position of joint j now: degrees for a revolute joint, the arm's length unit for a "
                     "prismatic one.",
    "GetJointVelocity": "The velocity of joint j now, in degrees (or length units) per second.",
    "GetHandPosition": "The hand position now, the origin of the last joint frame, as a 3x1 matrix [x; y; z] "
                       "in the base frame and the arm's length unit.",
    "NumJoints": "The number of joints of the loaded arm.",
    "SetJointAngle": (
        "Move joint j instantly to q (degrees, or length units for a prismatic joint), like the "
        "joint sliders. Only while no run is in progress, only inside the joint's range, and only to a pose "
        "where no link (and not the held object) touches something it does not touch already: an obstacle, "
        "another object, or the table of an arm whose file sets table_z; a refused move leaves the arm where "
        "it was. This is how a joint is moved back after a limit-switch trip or a collision."
    ),
    "Trace": (
        "Trace(1) turns the hand trace on: every tick from now on leaves a dot at the hand, so the dot "
        "spacing shows the hand speed (with the pen arm, the pen leaves ink where it touches the paper). "
        "Trace(0) turns it off."
    ),
    "Plot": (
        "Show the plots of the run: for every joint its position (red), velocity (blue) and acceleration "
        "(green) against time, with the position and velocity the polynomials commanded dashed in the same "
        "colours, and the trace of the hand. Called during a run (or before it starts), the "
        "plots are made when the run ends."
    ),
    "ExportM": (
        "Write the run as a MATLAB/Octave script at `path` (inside the working directory; missing folders "
        "are created): the data t, pos, vel, acc, the commanded cmd_pos and cmd_vel, and hand, then the same "
        "plots in MATLAB code. Called during a run (or before it starts), the file is written when the run ends."
    ),
    "PlaceBox": (
        "Put a movable box on the table: (x, y) the centre of its bottom face, w its width (along its own x), "
        "l its length, h its height (the arm's length unit), turned yaw degrees counterclockwise about the "
        'vertical; color one of "red", "green", "blue", "yellow", "orange", "black", "white", "gray". '
        "Returns its id (1, 2, ... over objects and obstacles, in order of placement)."
    ),
    "PlaceCylinder": (
        "Put a movable upright cylinder of radius r and height h on the table, centred at (x, y), in a colour "
        "as for PlaceBox. Returns its id."
    ),
    "PlaceObstacle": (
        "Put a fixed box (dark gray) on the table, as PlaceBox without a colour. A link or the held object "
        "touching it stops the run like a limit switch. Returns its id."
    ),
    "GetObjectPosition": (
        "The centre of the bottom face of object (or obstacle) id now, as a 3x1 matrix [x; y; z] in the base frame."
    ),
    "GetCameraImage": (
        "What the camera sees now: a rows-by-cols matrix of gray levels 0-255 (MATLAB's rgb2gray weights), "
        'row 1 at the top; GetCameraImage("red"), ("green") or ("blue") one colour channel. The table is '
        "light gray, obstacles dark gray, the arm blue-gray; top faces in full colour, side faces at 4/5. "
        "Nearer things hide what is behind them, the arm too: move it out of the way before looking."
    ),
    "GetCameraMatrix": (
        "The camera's 3x4 projection matrix P: [u; v; 1] is proportional to P*[x; y; z; 1], u the column and "
        "v the row (1-based, in pixels, the centre of a pixel at whole numbers), x, y, z in the base frame."
    ),
    "PixelToTable": "The 3x1 point of the table plane seen at pixel (u, v) (u the column, v the row).",
    "Threshold": "1 where img > t, else 0 (a binary image of the same size).",
    "Label": (
        "Number the 8-connected regions of the non-zero pixels of a binary image 1, 2, ... in scan order "
        "(row by row from the top, left to right); background pixels are 0."
    ),
    "NumRegions": "The number of regions in a label matrix from Label() (its largest label).",
    "RegionArea": "The area of region k of a label matrix, in pixels.",
    "RegionCentroid": "The centroid [u; v] of region k of a label matrix: its mean column and mean row (1-based).",
    "RegionOrientation": (
        "The orientation of region k in degrees, in (-90, 90]: the angle of the major axis of the ellipse with "
        "the same second moments, counterclockwise from the u axis as the image is shown (rows grow downward), "
        "as MATLAB's regionprops measures it."
    ),
    "Conv2": (
        "The 2-D convolution of img with kernel, the same size as img, as MATLAB's conv2(img, kernel, 'same'): "
        "the kernel is flipped, pixels outside the image are 0."
    ),
    "ImShow": "Show a matrix as a gray image: 0 black, 255 white (a 0/1 image: 0 black, 1 white); an image "
              "with negative values (a difference of channels, a Conv2 result) runs from its minimum (black) to "
              "255 (white), so 0 is no longer black. From "
              "`jointlang run`, --plot OUT.png writes the images in the order shown, the n-th as OUT-imageN.png.",
    "Grip": (
        "Grip(1) closes the gripper: if the hand (as GetHandPosition) is within the arm's grip tolerance of a "
        "movable object's top centre, it takes hold of it and the object moves rigidly with the hand. "
        "Grip(0) opens it: the held object is set down on the table straight below where it is."
    ),
    "Holding": "The id of the object the gripper holds, or 0.",
    "StudentSeed": (
        "A whole number from 0 to 999999 fixed by who the student is, for numbers that differ from student to "
        "student (seed + StudentSeed()): from the hub's user name while the student works, from nbgrader's "
        "student id while nbgrader grades the submission, and 0 where there is no student (a laptop)."
    ),
    "GetObjectYaw": "The yaw of object (or obstacle) id now: degrees counterclockwise about the vertical.",
    "EndRun": (
        "End the run in progress now, at the current tick, whether or not its polynomials are used up "
        "(StopTimerAt(GetTime()) in one word); without a run in progress it does nothing. After it, joints can "
        "be set and a new run started in the same cell."
    ),
    "GetRunHand": (
        "The hand position at every sample of the last run (the one in progress, or the one that ended last), "
        "as a 3xN matrix: column k is [x; y; z] at t = (k-1)*dt. An empty 3x0 matrix before any run."
    ),
    "checkRun": (
        "checkRun(what, start, finish, tol) is check() for a motion: it stops unless the last run (in progress "
        "or ended) started with every joint within tol of `start`, moved by its polynomials to within tol of "
        "`finish` (NumJoints x 1 joint values; an empty matrix zeros(0, 0) skips one of them), was not stopped "
        "by a limit switch or a collision, and the arm is still where the run left it (no joint set by hand "
        "since). Else it prints \"\u2713 what\" with the two poses and the run's length."
    ),
}


def _int_arg(value, what: str) -> int:
    if isinstance(value, float) and value.is_integer():
        return int(value)
    if isinstance(value, (int, np.integer)) and not isinstance(value, bool):
        return int(value)
    raise JointLangRuntimeError(f"{what} must be a whole number, got {value!r}")


def _pose(q) -> str:
    return "(" + ", ".join(_number(x) for x in q) + ")"


def _number(x: float) -> str:
    """A joint value as a check shows it: whole numbers without decimals, others to 3."""
    x = float(x) + 0.0
    return f"{x:.0f}" if x.is_integer() and abs(x) < 1e15 else f"{x:.3f}"


def _joint_values(value, n: int, what: str, name: str):
    """``start``/``finish`` of checkRun as n joint values, or None for an empty matrix (not checked)."""
    value = np.asarray(value, dtype=float)
    if value.size == 0:
        return None
    if value.ndim != 2 or 1 not in value.shape or value.size != n:
        raise JointLangRuntimeError(
            f"checkRun needs `{name}` as {n} joint values ({n}x1), not a {value.shape[0]}x{value.shape[1]} matrix",
            hint=f"{what}: one value per joint, or zeros(0, 0) to leave it unchecked")
    return value.ravel()


def check_run(robot: "Robot", what: str, start, finish, tol: float) -> str:
    """checkRun: the last run moved the arm from ``start`` to ``finish`` by its polynomials, with
    nothing set by hand at the start (the recording's first sample is the pose StartTimer() found),
    nothing stopping it, and nothing set by hand since (the pose now is its last sample)."""
    if not tol >= 0:
        raise JointLangRuntimeError(f"checkRun needs a tolerance of 0 or more, not {tol:g}")
    n = robot.arm.n
    start, finish = _joint_values(start, n, what, "start"), _joint_values(finish, n, what, "finish")
    rec = robot.recording
    if rec is None or len(rec) == 0:
        raise JointLangRuntimeError(
            f"{what}: no run was recorded; the arm has to move by its polynomials "
            "(PushJointPoly, then StartTimer())")
    if rec.end_reason == "limit":
        raise JointLangRuntimeError(f"{what}: the run was stopped: {rec.message}")
    first, last = rec.pos[0], rec.pos[-1]
    if start is not None:
        bad = np.flatnonzero(~(np.abs(first - start) <= tol))
        if bad.size:
            j = int(bad[0])
            raise JointLangRuntimeError(
                f"{what}: the run started with joint {j + 1} at {_number(first[j])}, expected "
                f"{_number(start[j])} \u00b1 {tol:g}: the arm starts where the task says, and moves from there "
                "by its polynomials")
    if not robot.running:
        moved = np.flatnonzero(~(np.abs(robot.q - last) <= 1e-9))
        if moved.size:
            j = int(moved[0])
            raise JointLangRuntimeError(
                f"{what}: joint {j + 1} is at {_number(robot.q[j])}, but the run left it at {_number(last[j])}: "
                "a joint was set by hand after the run")
        things = robot.workspace.things
        recorded = rec.objects[-1] if rec.objects.shape[1] else np.zeros((0, 4))
        for thing, seen in zip(things, recorded):
            now = np.array(thing.position[:2])
            if np.all(np.isfinite(seen[:2])) and not np.all(np.abs(now - seen[:2]) <= 1e-6):
                raise JointLangRuntimeError(
                    f"{what}: {thing.kind()} is at ({now[0]:.2f}, {now[1]:.2f}), but the run left it at "
                    f"({seen[0]:.2f}, {seen[1]:.2f}): it was moved by hand after the run")
    if finish is not None:
        bad = np.flatnonzero(~(np.abs(last - finish) <= tol))
        if bad.size:
            j = int(bad[0])
            raise JointLangRuntimeError(
                f"{what}: the run ended with joint {j + 1} at {_number(last[j])}, expected "
                f"{_number(finish[j])} \u00b1 {tol:g}")
    return f"\u2713 {what}: from {_pose(first)} to {_pose(last)} in {rec.duration:g} s\n"


def robot_builtins(robot: "Robot", host: ProgramHost) -> dict[str, Builtin]:
    """The interface built-ins bound to ``robot`` and ``host``."""

    def push(joint, c, duration):
        running = robot.running
        segment = robot.push(_int_arg(joint, "the joint number"), c, duration)
        dt = robot.arm.dt
        if not running and segment.duration <= dt + EPS:
            # planned before the run: a piece this short is sampled at one tick at most
            host.warn_at_call(
                f"the polynomial for joint {joint} lasts {segment.duration:g} s, no more than one tick "
                f"(dt = {dt:g} s): the simulator asks for its velocity at one tick at most, or at none when it "
                "falls between two ticks; give a polynomial several ticks")
        elif running and ticks_within(segment.start, segment.end, dt) == 0:
            # pushed during a run (feedback pushes one tick at a time): only one that no tick sees is lost
            host.warn_at_call(
                f"the polynomial for joint {joint} lasts {segment.duration:g} s and falls between two ticks "
                f"(dt = {dt:g} s), so the simulator never asks for its velocity: it does nothing; give it at "
                "least one tick")

    def set_joint(j, q):
        robot.set_joint(_int_arg(j, "the joint number"), q)

    def angle(j):
        return float(robot.q[robot.joint_index(_int_arg(j, "the joint number"))])

    def velocity(j):
        return float(robot.v[robot.joint_index(_int_arg(j, "the joint number"))])

    def hand():
        return robot.hand().reshape(3, 1).astype(float)

    def start():
        robot.start()
        host.timer_started()

    def place_box(x, y, w, l, h, yaw, color):
        return robot.place("box", x, y, (w, l, h), yaw, color_rgb(color), True)

    def place_cylinder(x, y, r, h, color):
        return robot.place("cylinder", x, y, (r, r, h), 0.0, color_rgb(color), True)

    def place_obstacle(x, y, w, l, h, yaw):
        return robot.place("box", x, y, (w, l, h), yaw, OBSTACLE_COLOR, False)

    def object_position(ident):
        return np.array(robot.workspace.get(_int_arg(ident, "the object id")).position).reshape(3, 1)

    def camera():
        return camera_of(robot.workspace, robot.arm)

    def camera_image(channel="gray"):
        settings = robot.workspace.camera
        # the render's depth and id buffers, its colour picture and the matrix made from it
        check_memory(32 * settings.width * settings.height, f"a {settings.width}x{settings.height} camera picture")
        rgb = picture_now(robot.workspace, robot.arm, robot.q)
        channels = {"red": 0, "green": 1, "blue": 2}
        if channel == "gray":
            return gray(rgb)
        if channel not in channels:
            raise JointLangRuntimeError(f"there is no channel '{channel}'",
                                        hint='use "red", "green" or "blue", or no argument for the gray image')
        return rgb[..., channels[channel]].astype(float)

    def pixel_to_table(u, v):
        return camera().pixel_to_table(u, v).reshape(3, 1)

    def region(f):
        return lambda labels, k: f(labels, _int_arg(k, "the region number"))

    def grip(close):
        robot.grip(bool(close))
        if close and not robot.workspace.held:
            hand = robot.hand()
            host.warn_at_call(
                f"Grip(1) closed the gripper on nothing: no movable object's top centre is within "
                f"{robot.arm.grip_tolerance:g} {robot.arm.length_unit} of the hand at ({hand[0]:.2f}, {hand[1]:.2f}, {hand[2]:.2f})")

    def end_run():
        if robot.running:
            robot.stop_at(robot.time)

    def run_hand():
        rec = robot.recording
        return np.zeros((3, 0)) if rec is None else rec.hand.T.astype(float)

    def show(img):
        if host.display is not None:
            host.display(vision.image_figure(img))

    def table():
        yield "PushJointPoly", (Param("joint", I), Param("c", M), Param("duration", D)), V, push
        yield "StartTimer", (), V, start
        yield "StopTimerAt", (Param("t", D),), V, robot.stop_at
        yield "Wait", (Param("s", D),), V, robot.wait
        yield "GetTime", (), D, lambda: float(robot.time)
        yield "GetJointAngle", (Param("j", I),), D, angle
        yield "GetJointVelocity", (Param("j", I),), D, velocity
        yield "GetHandPosition", (), M, hand
        yield "NumJoints", (), I, lambda: robot.arm.n
        yield "SetJointAngle", (Param("j", I), Param("q", D)), V, set_joint
        yield "Trace", (Param("on", I),), V, lambda on: robot.set_trace(bool(on))
        yield "Plot", (), V, host.request_plot
        yield "ExportM", (Param("path", S),), V, host.request_export
        yield "PlaceBox", tuple(Param(n, D) for n in ("x", "y", "w", "l", "h", "yaw")) + (Param("color", S),), I, place_box
        yield "PlaceCylinder", tuple(Param(n, D) for n in ("x", "y", "r", "h")) + (Param("color", S),), I, place_cylinder
        yield "PlaceObstacle", tuple(Param(n, D) for n in ("x", "y", "w", "l", "h", "yaw")), I, place_obstacle
        yield "GetObjectPosition", (Param("id", I),), M, object_position
        yield "GetCameraImage", (Param("channel", S),), M, camera_image
        yield "GetCameraMatrix", (), M, lambda: camera().matrix.copy()
        yield "PixelToTable", (Param("u", D), Param("v", D)), M, pixel_to_table
        yield "Threshold", (Param("img", M), Param("t", D)), M, vision.threshold
        yield "Label", (Param("binary", M),), M, vision.label
        yield "NumRegions", (Param("labels", M),), I, vision.num_regions
        yield "RegionArea", (Param("labels", M), Param("k", I)), D, region(vision.region_area)
        yield "RegionCentroid", (Param("labels", M), Param("k", I)), M, region(vision.region_centroid)
        yield "RegionOrientation", (Param("labels", M), Param("k", I)), D, region(vision.region_orientation)
        yield "Conv2", (Param("img", M), Param("kernel", M)), M, vision.conv2
        yield "ImShow", (Param("img", M),), V, show
        yield "Grip", (Param("close", I),), V, grip
        yield "Holding", (), I, lambda: robot.workspace.held
        yield "GetObjectYaw", (Param("id", I),), D, lambda ident: float(robot.workspace.get(_int_arg(ident, "the object id")).yaw)
        yield "EndRun", (), V, end_run
        yield "StudentSeed", (), I, lambda: student_seed(student_id())
        yield "GetRunHand", (), M, run_hand
        yield "checkRun", (Param("what", S), Param("start", M), Param("finish", M), Param("tol", D)), V, \
            lambda what, start, finish, tol: check_run(robot, what, start, finish, tol)

    optional = {"GetCameraImage": 0}   # how many parameters are required where not all are
    prints = {"checkRun"}              # returns the text of its success line
    return {name: Builtin(name, params, ret, DOCS[name], func, optional.get(name), prints=name in prints)
            for name, params, ret, func in table()}
