"""A lane for the few browser messages a running cell must hear.

The kernel serves its shell channel one request at a time, so a widget's
message waits behind the cell that is running -- and behind every cell Run All
queued.  The one thing a paced run waits for, "this view is drawing", must not:
ipykernel 7 can hand a comm's messages to a subshell (a thread of its own with
its own event loop), so the view's ``drawing`` reply is routed to one and heard
while the main thread waits before t = 0.  Without ipykernel's subshells (an
older kernel, a test without a kernel) there is no lane, and nothing waits.
"""

from __future__ import annotations

import threading
from typing import Callable

_lane: list[str | None] = []  # the subshell id, made once per kernel process ([None]: none possible)
_made = threading.Lock()


def _kernel():
    try:
        from ipykernel.kernelbase import Kernel
    except ImportError:
        return None
    return Kernel.instance() if Kernel.initialized() else None


def _make_lane() -> str | None:
    kernel = _kernel()
    thread = getattr(kernel, "shell_channel_thread", None) if kernel is not None else None
    if thread is None or not hasattr(thread, "manager"):
        return None
    manager = thread.manager
    create = getattr(manager, "_create_subshell", None)
    if create is None:
        return None
    made: dict[str, str | None] = {}
    done = threading.Event()

    def on_shell_channel_thread() -> None:  # subshells are made on the shell channel's thread only
        try:
            made["id"] = create()
        except Exception:  # an ipykernel whose subshells work otherwise: no lane
            made["id"] = None
        done.set()

    thread.io_loop.add_callback(on_shell_channel_thread)
    return made.get("id") if done.wait(5.0) else None


def lane() -> str | None:
    """The subshell id of the lane (made on first use), or None where there can be none."""
    with _made:
        if not _lane:
            _lane.append(_make_lane())
        return _lane[0]


def route(widget, takes: Callable[[object], bool]) -> bool:
    """Let the messages of ``widget`` for which ``takes(data)`` holds go by the lane; whether there is one."""
    comm = getattr(widget, "comm", None)
    if comm is None or not hasattr(comm, "_reply_subshell_for"):
        return False
    subshell = lane()
    if subshell is None:
        return False
    usual = comm._reply_subshell_for

    def reply_subshell_for(data, default):
        return subshell if takes(data) else usual(data, default)

    comm._reply_subshell_for = reply_subshell_for
    return True
