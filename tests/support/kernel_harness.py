"""In-process kernel harness in the style of metakernel's ``tests/utils.py``.

The kernel is built without sockets: IOPub goes to a :class:`CaptureSocket` that
decodes every message, stdout/stderr are captured around each request. This keeps
the protocol-level behaviour (replies, ``error``/``execute_result``/``display_data``
messages, parent headers) testable in milliseconds.
"""

from __future__ import annotations

import contextlib
import io
import json
import logging
import os
import signal
import threading
import time
from dataclasses import dataclass, field

from jupyter_client.session import Session
from traitlets.config import Config

from jointlang_kernel.pacing import Pacing

LOG = io.StringIO()


class CaptureSocket:
    """Stands in for the IOPub socket; keeps the decoded messages."""

    def __init__(self) -> None:
        self.messages: list[dict] = []

    def send_multipart(self, parts, copy=True, **kwargs) -> None:
        parts = [bytes(p) for p in parts]
        at = parts.index(b"<IDS|MSG>")
        header, parent, metadata, content = (json.loads(p) for p in parts[at + 2: at + 6])
        self.messages.append({"header": header, "msg_type": header["msg_type"], "parent_header": parent,
                              "metadata": metadata, "content": content})

    def take(self) -> list[dict]:
        messages, self.messages = self.messages, []
        return messages


@dataclass
class Result:
    reply: dict
    messages: list[dict] = field(default_factory=list)
    stdout: str = ""
    stderr: str = ""

    def of_type(self, msg_type: str) -> list[dict]:
        return [m for m in self.messages if m["msg_type"] == msg_type]

    @property
    def error_text(self) -> str:
        """The error traceback without ANSI colours."""
        import re

        return re.sub(r"\x1b\[[0-9;]*m", "", "\n".join(self.reply.get("traceback", [])))


_KERNEL = None
_REQUESTS = 0


def ok(result: Result) -> Result:
    """``result`` of a request that must have succeeded."""
    assert result.reply["status"] == "ok", result.error_text
    return result


def get_kernel():
    """The process's kernel (ipykernel's comms talk to the ``Kernel.instance()`` singleton)."""
    global _KERNEL
    if _KERNEL is None:
        from jointlang_kernel.kernel.kernel import JointLangKernel

        log = logging.getLogger("jointlang-test-kernel")
        log.addHandler(logging.StreamHandler(LOG))
        _KERNEL = JointLangKernel.instance(
            session=Session(),
            iopub_socket=CaptureSocket(),
            log=log,
            config=Config({"HistoryManager": {"hist_file": ":memory:"}}),
        )
        _KERNEL.shell.display_pub.pub_socket = _KERNEL.iopub_socket
    return _KERNEL


def fresh_kernel():
    """The kernel with a new session and default settings."""
    kernel = get_kernel()
    kernel._session = None
    kernel.pacing = Pacing()  # JOINTLANG_SPEED=max (conftest.py): headless tests run at full speed
    kernel.iopub_socket.take()
    return kernel


def run(coro):
    """Drive a handler coroutine that never awaits (asyncio.run would take over SIGINT)."""
    try:
        coro.send(None)
    except StopIteration as stop:
        return stop.value
    coro.close()
    raise RuntimeError("the handler awaited; the in-process harness cannot run it")


def _request(kernel, msg_type: str, content: dict) -> dict:
    global _REQUESTS
    _REQUESTS += 1
    msg = kernel.session.msg(msg_type, content)
    msg["header"]["msg_id"] = f"test-{_REQUESTS}"
    kernel.set_parent([b"test"], msg, channel="shell")
    return msg


def execute(kernel, code: str, *, silent: bool = False, store_history: bool = True,
            user_expressions: dict | None = None) -> Result:
    """Run one execute request; the reply, the IOPub messages and the captured streams."""
    msg = _request(kernel, "execute_request", {"code": code, "silent": silent})
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        reply = run(kernel.do_execute(code, silent, store_history=store_history,
                                      user_expressions=user_expressions))
    messages = kernel.iopub_socket.take()
    for m in messages:
        assert m["parent_header"].get("msg_id") == msg["header"]["msg_id"], m
    return Result(reply, messages, out.getvalue(), err.getvalue())


def execute_interrupted(kernel, code: str, *, after: float) -> tuple[Result, float]:
    """Execute ``code`` and send this process SIGINT (the kernel's interrupt) ``after`` seconds
    into it; returns the result and the seconds from the signal to the reply."""
    sent = []

    def interrupt():
        sent.append(time.perf_counter())
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(after, interrupt)
    timer.start()
    result = execute(kernel, code)
    stopped = time.perf_counter()
    timer.join()
    return result, stopped - sent[0]


def complete(kernel, code: str, cursor_pos: int | None = None) -> dict:
    _request(kernel, "complete_request", {"code": code, "cursor_pos": cursor_pos})
    return run(kernel.do_complete(code, len(code) if cursor_pos is None else cursor_pos))


def inspect(kernel, code: str, cursor_pos: int | None = None) -> dict:
    _request(kernel, "inspect_request", {"code": code, "cursor_pos": cursor_pos})
    return run(kernel.do_inspect(code, len(code) if cursor_pos is None else cursor_pos))


def is_complete(kernel, code: str) -> dict:
    return run(kernel.do_is_complete(code))
