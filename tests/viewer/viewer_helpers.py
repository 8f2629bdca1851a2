"""Helpers of the viewer tests: the real Robot, moved by velocity polynomials as a program moves it."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from jointlang_kernel.robot.robot import Robot


def cubic_velocity(delta: float, seconds: float) -> list[float]:
    """Velocity coefficients (lowest order first) of a rest-to-rest cubic move by ``delta`` in ``seconds``."""
    return [0.0, 6.0 * delta / seconds**2, -6.0 * delta / seconds**3]


def queue_move(robot: Robot, target, seconds: float) -> None:
    """Queue a rest-to-rest move of every joint from where its queue ends to ``target``."""
    start = getattr(robot, "_queued_to", robot.q)
    for i, (a, b) in enumerate(zip(start, target)):
        robot.push(i + 1, cubic_velocity(float(b) - float(a), seconds), seconds)
    robot._queued_to = np.asarray(target, dtype=float)


def move(robot: Robot, target, seconds: float = 3.0) -> None:
    """Run one program: StartTimer, a cubic move to ``target``, run to the end."""
    queue_move(robot, target, seconds)
    robot.start()
    robot.finish()
    del robot._queued_to


def session_for(robot: Robot, workdir) -> SimpleNamespace:
    """The part of a Session the viewer uses: its robot and working directory."""
    return SimpleNamespace(robot=robot, workdir=workdir)


def browser_message(widget, data: dict, buffers=()) -> None:
    """Deliver a comm message from the browser to ``widget`` the way ipykernel does (its comm's handler)."""
    widget.comm.handle_msg({"content": {"comm_id": widget.comm.comm_id, "data": data}, "buffers": list(buffers)})


def browser_sends(widget, content: dict) -> None:
    """A widget's own (custom) message from the browser, e.g. a slider drag."""
    browser_message(widget, {"method": "custom", "content": content})


def browser_sets(widget, state: dict) -> None:
    """The browser writing synced values of ``widget`` (what ipywidgets' front end sends)."""
    browser_message(widget, {"method": "update", "state": state, "buffer_paths": []})


def drag(panel, joint: int, value) -> None:
    """The user dragging slider ``joint`` (0-based) of a ``%view`` panel to ``value``."""
    controls = panel.controls
    browser_sends(controls, {"type": "drag", "joint": joint, "value": value, "epoch": controls.epoch})


def act(panel, kind: str, **content) -> None:
    """The user's action ``kind`` on a ``%view`` panel's controls (``home``, ``trace`` with ``value``,
    ``speed`` with ``label``, ``replay`` with ``frame``, ...), as the page sends it."""
    if kind == "replay":
        content.setdefault("epoch", panel.controls.epoch)
    browser_sends(panel.controls, {"type": kind, **content})
