"""The robustness suites' view of a kernel: each request's output gathered into a Reply, with timings."""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from queue import Empty

import kernels
import psutil
from kernels import ANSI

# a two-link planar arm with a 0.01 s tick: a run of Wait()s long enough to be interrupted
SOAK_ARM = """\
name = "soak_arm"
length_unit = "cm"
dt = 0.01
[[joints]]
name = "shoulder"
theta = 0.0
d = 0.0
a = 35.0
alpha = 0.0
range = [-180.0, 180.0]
max_accel = 180.0
home = 0.0
[[joints]]
name = "elbow"
theta = 0.0
d = 0.0
a = 35.0
alpha = 0.0
range = [-190.0, 190.0]
max_accel = 180.0
home = 180.0
"""


def start(workdir: Path):
    """(manager, client) of a new ``jointlang`` kernel running in ``workdir``."""
    return kernels.start("jointlang", workdir, workdir / ".ipython", OPENBLAS_NUM_THREADS="1")


def kernel_process(km) -> psutil.Process:
    return psutil.Process(km.provisioner.process.pid)


@dataclass
class Reply:
    status: str
    ename: str = ""
    traceback: str = ""
    stdout: str = ""
    stderr: str = ""
    result: str | None = None
    displays: list[dict] = field(default_factory=list)
    seconds: float = 0.0
    replied_at: float = 0.0      # perf_counter() when the shell reply arrived


def collect(kc, msg_id: str, timeout: float = 60.0) -> Reply:
    """The shell reply and the IOPub output of request ``msg_id`` (until its 'idle')."""
    deadline = time.monotonic() + timeout
    reply = None
    while reply is None:
        msg = kc.get_shell_msg(timeout=max(0.1, deadline - time.monotonic()))
        if msg["parent_header"].get("msg_id") == msg_id:
            reply = msg["content"]
    out = Reply(reply["status"], reply.get("ename", ""), ANSI.sub("", "\n".join(reply.get("traceback", []))))
    out.replied_at = time.perf_counter()
    while True:
        try:
            msg = kc.get_iopub_msg(timeout=max(0.1, deadline - time.monotonic()))
        except Empty:
            raise TimeoutError(f"no 'idle' for {msg_id}") from None
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        kind, content = msg["msg_type"], msg["content"]
        if kind == "status" and content["execution_state"] == "idle":
            return out
        if kind == "stream":
            if content["name"] == "stdout":
                out.stdout += content["text"]
            else:
                out.stderr += content["text"]
        elif kind == "execute_result":
            out.result = content["data"].get("text/plain")
        elif kind == "display_data":
            out.displays.append(content["data"])


def run(kc, code: str, timeout: float = 60.0) -> Reply:
    started = time.perf_counter()
    reply = collect(kc, kc.execute(code), timeout)
    reply.seconds = time.perf_counter() - started
    return reply


def run_interrupted(km, kc, code: str, after: float, timeout: float = 30.0) -> tuple[Reply, float]:
    """Start ``code``, interrupt the kernel ``after`` seconds later; the reply and the latency in s."""
    msg_id = kc.execute(code)
    time.sleep(after)
    sent = time.perf_counter()
    km.interrupt_kernel()
    reply = collect(kc, msg_id, timeout)
    return reply, reply.replied_at - sent
