"""What a robot tells its observers: every event, named once, as one method each.

An observer (a view, a ``%view`` panel, its stored picture, the session) subclasses
:class:`RobotObserver` and overrides the events it cares about; the others do nothing.
The robot calls them in ``robot.observers`` order, after its own state has changed, so an
observer reads the robot (``q``, ``k``, ``recording``, ``workspace``, ``trace``, ``trip`` ...)
and never guesses.  During a run the robot tells of the ticks once per simulated block
(one tick per block when paced, up to ``run.BLOCK`` at full speed), not tick by tick: the
samples are in the recording, so an observer that wants single ticks reads them from there.
"""

from __future__ import annotations


class RobotObserver:
    """Watches one robot; every method is an event and does nothing unless overridden."""

    def arm_changed(self, robot) -> None:
        """Another arm was loaded (or the robot was reset): the arm, the pose and the queues are new."""

    def pose_changed(self, robot) -> None:
        """The arm was put at a new pose outside a run (SetJointAngle, ``%pose``, the sliders)."""

    def scene_changed(self, robot) -> None:
        """Things were placed, a scene loaded, or the gripper opened or closed (``robot.workspace``)."""

    def trace_changed(self, robot) -> None:
        """``robot.trace`` or ``robot.keep_traces`` was set."""

    def run_started(self, robot) -> None:
        """StartTimer(): a run began; ``robot.recording`` holds its t = 0 sample."""

    def ticks(self, robot, start: int, stop: int) -> None:
        """Samples ``start`` to ``stop - 1`` of ``robot.recording`` (sample k is tick k) were just
        recorded; ``robot.q``, ``robot.v`` and ``robot.k`` are those of tick ``stop - 1``."""

    def run_ended(self, robot) -> None:
        """The run ended (done, stopped, a trip, a collision, an emergency stop);
        ``robot.recording.end_reason`` says how."""


EVENTS = tuple(name for name in vars(RobotObserver) if not name.startswith("_"))
