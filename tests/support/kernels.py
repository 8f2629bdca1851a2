"""Real kernels over jupyter_client, for every suite that starts one: the environment a test kernel
runs in, and the few ways tests talk to it (run a cell and collect its output, wait for idle)."""

from __future__ import annotations

import os
import re
import time
from pathlib import Path

from jupyter_client.manager import start_new_kernel

REPO = Path(__file__).resolve().parents[2]
ANSI = re.compile(r"\x1b\[[0-9;]*m")
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"


def kernel_env(ipython_dir: Path | str, speed: str = "max", **extra: str) -> dict[str, str]:
    """This checkout's JointLang on the path, the arm unpaced (or at ``speed``), and a history
    database and profile of the test's own."""
    env = dict(os.environ)
    env["JOINTLANG_SPEED"] = speed
    env["IPYTHONDIR"] = str(ipython_dir)
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    env.update(extra)
    return env


def start(kernel_name: str, cwd: Path | str, ipython_dir: Path | str, speed: str = "max", **extra: str):
    """(manager, client) of a new kernel of ``kernel_name`` working in ``cwd``."""
    return start_new_kernel(kernel_name=kernel_name, env=kernel_env(ipython_dir, speed, **extra), cwd=str(cwd),
                            startup_timeout=60)


def reply_to(kc, msg_id: str, timeout: float = 30) -> dict:
    """The shell reply to ``msg_id`` (replies to earlier requests are skipped)."""
    reply = kc.get_shell_msg(timeout=timeout)
    while reply["parent_header"].get("msg_id") != msg_id:
        reply = kc.get_shell_msg(timeout=timeout)
    return reply


def messages_until_idle(kc, msg_id: str, timeout: float = 30) -> list[dict]:
    """The IOPub messages of request ``msg_id``, up to its 'idle'."""
    messages = []
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            return messages
        messages.append(msg)


def run(kc, code: str, timeout: float = 60):
    """Execute and collect (reply, IOPub messages of this request up to its idle)."""
    msg_id = kc.execute(code)
    reply = reply_to(kc, msg_id, timeout)
    return reply, messages_until_idle(kc, msg_id, timeout)


def ok(kc, code: str, timeout: float = 60) -> list[dict]:
    """Execute a cell that must succeed; its IOPub messages."""
    reply, messages = run(kc, code, timeout)
    assert reply["content"]["status"] == "ok", (code, reply["content"], messages)
    return messages


def wait_idle(kc, msg_id: str, timeout: float = 30) -> None:
    """Until the kernel is idle after ``msg_id`` (after an error, requests sent earlier are aborted)."""
    messages_until_idle(kc, msg_id, timeout)


def start_running(kc, code: str, settle: float = 0.0) -> str:
    """Send a cell and return once the kernel is busy with it (an interrupt before that is ignored)."""
    msg_id = kc.execute(code)
    while True:
        msg = kc.get_iopub_msg(timeout=30)
        if msg["parent_header"].get("msg_id") == msg_id and msg["msg_type"] == "execute_input":
            break
    time.sleep(settle)
    return msg_id


def stream(messages, name: str = "stdout") -> str:
    return "".join(m["content"]["text"] for m in messages
                   if m["msg_type"] == "stream" and m["content"]["name"] == name)


def displayed(messages, mime: str) -> list:
    return [m["content"]["data"][mime] for m in messages
            if m["msg_type"] in ("display_data", "execute_result") and mime in m["content"]["data"]]


def result_text(messages) -> str:
    return next(m["content"]["data"]["text/plain"] for m in messages if m["msg_type"] == "execute_result")


def plain(lines) -> str:
    """Traceback lines as the reader sees them (no ANSI styling)."""
    return ANSI.sub("", "\n".join(lines))
