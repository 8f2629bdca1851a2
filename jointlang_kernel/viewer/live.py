"""Which ``%view`` panels of a robot still follow it: the newest few, in one registry.

The panels (:mod:`.panel`) register here and ``%camera`` (:mod:`.camera_view`) finds
the panels to show its picture in, without either module importing the other.
"""

from __future__ import annotations

import weakref

LIVE_PANELS_PER_SESSION = 3

_panels: "weakref.WeakKeyDictionary[object, list]" = weakref.WeakKeyDictionary()


def live_panels(robot) -> list:
    """The robot's panels that still follow it (the newest last)."""
    return list(_panels.get(robot, []))


def register(robot, panel) -> list:
    """Add ``panel`` as the robot's newest; the panels that are no longer live (oldest first)."""
    live = _panels.setdefault(robot, [])
    live.append(panel)
    retired = []
    while len(live) > LIVE_PANELS_PER_SESSION:
        retired.append(live.pop(0))
    return retired
