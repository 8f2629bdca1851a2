"""A real IPython kernel (the ``python3`` kernelspec) with this checkout's JointLang on its path,
and the few helpers the tests need to talk to it over jupyter_client."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

from jupyter_client.manager import start_new_kernel

REPO = Path(__file__).resolve().parents[2]
ANSI = re.compile(r"\x1b\[[0-9;]*m")
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"


def start(cwd: Path, ipython_dir: Path, speed: str = "max"):
    """(manager, client) of a fresh python3 kernel working in ``cwd``."""
    env = dict(os.environ)
    env["JOINTLANG_SPEED"] = speed
    env["IPYTHONDIR"] = str(ipython_dir)      # a history database and profile of its own
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    return start_new_kernel(kernel_name="python3", env=env, cwd=str(cwd))


def run(kc, code: str, timeout: float = 60):
    """Execute and collect (reply, IOPub messages of this request up to its idle)."""
    msg_id = kc.execute(code)
    reply = kc.get_shell_msg(timeout=timeout)
    while reply["parent_header"].get("msg_id") != msg_id:
        reply = kc.get_shell_msg(timeout=timeout)
    messages = []
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            return reply, messages
        messages.append(msg)


def ok(kc, code: str, timeout: float = 60) -> list[dict]:
    """Execute a cell that must succeed; its IOPub messages."""
    reply, messages = run(kc, code, timeout)
    assert reply["content"]["status"] == "ok", (code, reply["content"], messages)
    return messages


def stream(messages, name: str = "stdout") -> str:
    return "".join(m["content"]["text"] for m in messages
                   if m["msg_type"] == "stream" and m["content"]["name"] == name)


def displayed(messages, mime: str) -> list:
    return [m["content"]["data"][mime] for m in messages
            if m["msg_type"] in ("display_data", "execute_result") and mime in m["content"]["data"]]


def plain(lines) -> str:
    """Traceback lines as the reader sees them (no ANSI styling)."""
    return ANSI.sub("", "\n".join(lines))


def start_running(kc, code: str, settle: float = 0.0) -> str:
    """Send a cell and return once the kernel is busy with it."""
    msg_id = kc.execute(code)
    while True:
        msg = kc.get_iopub_msg(timeout=30)
        if msg["parent_header"].get("msg_id") == msg_id and msg["msg_type"] == "execute_input":
            break
    time.sleep(settle)
    return msg_id


def reply_to(kc, msg_id: str, timeout: float = 30) -> dict:
    reply = kc.get_shell_msg(timeout=timeout)
    while reply["parent_header"].get("msg_id") != msg_id:
        reply = kc.get_shell_msg(timeout=timeout)
    return reply


def wait_idle(kc, msg_id: str, timeout: float = 30) -> None:
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if (msg["parent_header"].get("msg_id") == msg_id and msg["msg_type"] == "status"
                and msg["content"]["execution_state"] == "idle"):
            return
