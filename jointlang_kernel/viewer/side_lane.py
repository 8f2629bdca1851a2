"""A lane for the few browser messages a running cell must hear.

The kernel serves its shell channel one request at a time, so a widget's
message waits behind the cell that is running -- and behind every cell Run All
queued.  The one thing a paced run waits for, "this view is drawing", must not.
ipykernel 7 reads every message on a thread of its own (the shell channel
thread) and asks each comm where its messages go (``_reply_subshell_for``); the
lane hears the messages it wants right there, as they arrive, and lets them go
on to the main shell as usual, which handles them again in their turn after the
cell (hearing them twice changes nothing).  No subshell is made: a subshell
reports busy and idle for each message it handles, and a page takes that idle
for the whole kernel's, in the middle of a running cell.  Without a shell
channel thread (an older kernel, a test without a kernel) there is no lane, and
nothing waits.
"""

from __future__ import annotations

from typing import Callable


def _kernel():
    try:
        from ipykernel.kernelbase import Kernel
    except ImportError:
        return None
    return Kernel.instance() if Kernel.initialized() else None


def route(widget, hear: Callable[[object], None]) -> bool:
    """Give ``hear`` the data of each comm message of ``widget`` on the shell channel thread, as it
    arrives (``hear`` must be quick and thread-safe: it sets events); whether there is such a lane."""
    kernel = _kernel()
    comm = getattr(widget, "comm", None)
    if kernel is None or getattr(kernel, "shell_channel_thread", None) is None:
        return False
    if comm is None or not hasattr(comm, "_reply_subshell_for"):
        return False
    usual = comm._reply_subshell_for

    def reply_subshell_for(data, default):
        try:
            hear(data)
        except Exception:  # hearing early only hastens what the main shell does with the message anyway
            pass
        return usual(data, default)

    comm._reply_subshell_for = reply_subshell_for
    return True
