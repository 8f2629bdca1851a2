"""A JupyterHub under a class's load: N students at once, measured from outside.

Starts ``jupyterhub`` with ``configurable-http-proxy``, the dummy authenticator and the simple
local-process spawner on 127.0.0.1 (the configuration of ``tests/hub``), creates N students through
the hub's REST API with a token of its own, spawns their servers, takes a token per student, and
starts one ``jointlang`` kernel per student. The single-user servers run with the configuration the
image sets (``binder/postBuild``): JointLang's kernel websocket connection, which sends every message at
once (``jointlang_kernel/server.py``). Once every kernel has done what it does after it starts
(as the kernels of students who have opened the lesson's notebook have), every student at once,
over the kernel websocket through the proxy (protocol-level clients, no browser, speaking the
websocket protocol JupyterLab 4 and Notebook 7 ask for, ``v1.kernel.websocket.jupyter.org``; each
answers the 3D view as a page that draws at once would), runs ``%arm``, ``%view`` (its widget
models arrive over the websocket), ``%speed 1``, a paced 3 s run and 10 trivial cells. Reported per N:

- a trivial cell's round trip (request sent to reply received), median and p95 over all students;
- the ``%view`` cell's time, the kernel CPU it cost (read from outside, the kernel process's own
  CPU time) and the widget models it opened;
- the paced run's cell time, and the time from sending it to its first frame at the client;
- frames received against frames sent: the kernel's frames are deterministic in simulated time,
  so "sent" is counted on a reference kernel driven over its own ZMQ sockets (no server, no proxy);
- memory per student (RSS of the single-user server and its kernel), the CPU seconds each student's
  server and kernel spent over the load phase, and the hub's and the proxy's;
- any kernel or server that died.

Then: the sizing (memory per student, students per core at the measured delays, against the
targets), the idle-culler settings to go with it, one student on jupyter_server's default kernel
websocket (Nagle's algorithm on) against the configured one, and a first lesson against a returning
one (``benchmarks/kernel/cold_start.py``, kernels without the hub: the hub's students all have new
homes, so every lesson above is a first one).

Bounded: every wait has a deadline and ``--timeout`` bounds each N; everything it started is
stopped (the hub's process group, then any single-user server or kernel still alive, by pid).
Run from the repository root: ``python benchmarks/hub/run.py [--students 1 10 20 30]``.
The figures depend on what else the machine runs: the load average is printed with them.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
import urllib.request
import uuid
from dataclasses import dataclass, field
from pathlib import Path

import psutil
from tornado.httpclient import HTTPRequest
from jupyter_server.services.kernels.connection.base import deserialize_msg_from_ws_v1, serialize_msg_to_ws_v1
from tornado.websocket import websocket_connect

REPO = Path(__file__).resolve().parents[2]
for _helpers in ("support", "viewer", "hub"):  # what tests/conftest.py puts on the path for the hub test
    sys.path.insert(0, str(REPO / "tests" / _helpers))
from lab_harness import free_port, stop_process_group  # noqa: E402
from test_hub_jupyterhub import _hub_config  # noqa: E402  (the hub configuration the hub test uses)

sys.path.insert(0, str(REPO / "benchmarks" / "kernel"))
import cold_start  # noqa: E402  (a first lesson against a returning one)

sys.path.insert(0, str(REPO))
from jointlang_kernel.server import CLASS_NAME as NODELAY_CLASS, IMAGE_SERVER_CONFIG  # noqa: E402

#: the targets a class's hub is sized by (at N = 20 on the 2-core machine)
TARGET_P95_MS, TARGET_RUN_S, TARGET_VIEW_CPU_S, TARGET_COLD_S = 200.0, 3.5, 0.2, 0.3

RUN = ("Trace(1);\nmatrix c1 = [0; 20; -20.0/3];\nmatrix c2 = [0; -40; 40.0/3];\n"
       "PushJointPoly(1, c1, 3);\nPushJointPoly(2, c2, 3);\nStartTimer();\nWait(3);")
TRIVIAL = "int x = 1;"
TRIVIAL_CELLS = 10


@dataclass
class Student:
    name: str
    token: str = ""
    kernel: str = ""
    round_trips: list[float] = field(default_factory=list)
    view_s: float = 0.0
    view_cpu_s: float | None = None
    view_models: int = 0
    process: psutil.Process | None = None   # the kernel
    cpu_s: float = 0.0                      # the server's and the kernel's over the load phase
    run_s: float = 0.0
    first_frame_s: float | None = None
    frames: int = 0
    errors: list[str] = field(default_factory=list)
    rss_mb: float = 0.0


def cpu_seconds(processes) -> float:
    """User and system CPU seconds of ``processes`` so far (those gone count nothing)."""
    total = 0.0
    for p in processes:
        if p is None:
            continue
        try:
            total += sum(p.cpu_times()[:2])
        except psutil.Error:
            pass
    return total


def tree(process: psutil.Process) -> list[psutil.Process]:
    try:
        return [process, *process.children(recursive=True)]
    except psutil.Error:
        return []


def kernel_process(server: psutil.Process, kernel_id: str) -> psutil.Process | None:
    """The kernel process of ``kernel_id`` under a single-user server (its connection file names it)."""
    for p in tree(server)[1:]:
        try:
            if any(kernel_id in arg for arg in p.cmdline()):
                return p
        except psutil.Error:
            continue
    return None


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, round(q * (len(ordered) - 1))))]


# --- the hub -------------------------------------------------------------------------------------

class Hub:
    def __init__(self, tmp: Path, token: str, nodelay: bool = True) -> None:
        self.tmp, self.token = tmp, token
        self.port, hub_port, api_port = free_port(), free_port(), free_port()
        config = _hub_config(tmp, self.port, hub_port, api_port) + f"""
c.JupyterHub.services = [{{"name": "bench", "api_token": {token!r}}}]
c.JupyterHub.load_roles = [{{"name": "bench", "services": ["bench"],
                            "scopes": ["admin:users", "admin:servers", "tokens", "access:servers"]}}]
c.JupyterHub.concurrent_spawn_limit = 200
c.JupyterHub.active_server_limit = 0
"""
        (tmp / "jupyterhub_config.py").write_text(config)
        for name in ("user-config",):
            (tmp / name).mkdir(exist_ok=True)
        server_config = {"LabApp": {"news_url": "", "check_for_updates_class": "jupyterlab.NeverCheckForUpdate"}}
        server_config.update(json.loads(json.dumps(IMAGE_SERVER_CONFIG)))  # what binder/postBuild configures
        if not nodelay:  # jupyter_server's own kernel websocket, for the comparison
            del server_config["ServerApp"]["kernel_websocket_connection_class"]
        (tmp / "user-config" / "jupyter_server_config.json").write_text(json.dumps(server_config))
        self.base = f"http://127.0.0.1:{self.port}"
        self.log = tmp / "hub.log"
        self.proc: subprocess.Popen | None = None
        self.seen: dict[int, float] = {}  # pid -> start time of every process of the hub's tree

    def start(self, deadline: float) -> None:
        env = dict(os.environ)
        env.pop("JOINTLANG_SPEED", None)  # the students' cells pace with %speed 1
        with open(self.log, "wb") as out:
            self.proc = subprocess.Popen([sys.executable, "-m", "jupyterhub", "-f", str(self.tmp / "jupyterhub_config.py")],
                                         cwd=self.tmp, env=env, stdout=out, stderr=subprocess.STDOUT,
                                         start_new_session=True)
        while True:
            if self.proc.poll() is not None:
                raise RuntimeError("JupyterHub exited:\n" + self.log.read_text(errors="replace")[-3000:])
            try:
                self.api("GET", "")
                return
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError("JupyterHub did not start:\n" + self.log.read_text(errors="replace")[-3000:])
            time.sleep(0.5)

    def api(self, method: str, path: str, body: dict | None = None, token: str | None = None):
        data = None if body is None else json.dumps(body).encode()
        request = urllib.request.Request(f"{self.base}/hub/api/{path}", data=data, method=method,
                                         headers={"Authorization": f"token {token or self.token}"})
        with urllib.request.urlopen(request, timeout=60) as r:
            text = r.read()
            return json.loads(text) if text else None

    def processes(self) -> dict[str, psutil.Process]:
        """The hub itself, its proxy, and every single-user server by user name."""
        found = {}
        root = psutil.Process(self.proc.pid)
        for p in [root, *root.children(recursive=True)]:
            try:
                self.seen[p.pid] = p.create_time()
                cmd = " ".join(p.cmdline())
                if p.pid == root.pid:
                    found["hub"] = p
                elif "configurable-http-proxy" in cmd:
                    found["proxy"] = p
                elif "jupyterhub.singleuser" in cmd:
                    found[f"user:{p.environ().get('JUPYTERHUB_USER', '?')}"] = p
            except psutil.Error:
                continue
        return found

    def stop(self) -> None:
        if self.proc is not None:
            try:
                self.processes()
            except psutil.Error:
                pass
            stop_process_group(self.proc, grace=30.0)
        for pid, started in self.seen.items():  # what outlived the hub: only the processes it started
            try:
                p = psutil.Process(pid)
                if p.create_time() == started:
                    p.kill()
            except psutil.Error:
                pass


# --- one student over the websocket --------------------------------------------------------------

#: the kernel websocket protocol JupyterLab 4 and Notebook 7 ask for: the server forwards the
#: kernel's message parts as they are, without parsing and re-encoding each message as JSON
V1_PROTOCOL = "v1.kernel.websocket.jupyter.org"


def decode(frame: bytes) -> dict:
    """A kernel message from the server's websocket in the v1 protocol (its buffers left out)."""
    channel, parts = deserialize_msg_from_ws_v1(frame)
    header, parent, metadata, content = (json.loads(p) for p in parts[:4])
    return {"channel": channel, "header": header, "parent_header": parent, "metadata": metadata,
            "content": content, "msg_type": header.get("msg_type")}


def encode(channel: str, header: dict, content: dict) -> bytes:
    parts = [json.dumps(part).encode() for part in (header, {}, {}, content)]
    return serialize_msg_to_ws_v1(parts, channel)


class Channel:
    """One student's kernel websocket.  It answers the 3D view as a page that draws at once does
    (``model`` when the view's model opens, ``drawing`` when the kernel asks before a paced run),
    so a paced run starts as it would in a student's browser, without the wait for a page that
    a client with no page would cost."""

    def __init__(self, ws, session: str) -> None:
        self.ws, self.session = ws, session
        self.views: set[str] = set()  # comm ids of the 3D views opened

    def send(self, msg_type: str, content: dict) -> str:
        msg_id = uuid.uuid4().hex
        header = {"msg_id": msg_id, "msg_type": msg_type, "session": self.session,
                  "username": "student", "version": "5.3", "date": ""}
        self.ws.write_message(encode("shell", header, content), binary=True)
        return msg_id

    def execute(self, code: str) -> str:
        return self.send("execute_request", {"code": code, "silent": False, "store_history": True,
                                             "user_expressions": {}, "allow_stdin": False, "stop_on_error": True})

    def answer_as_a_page(self, msg: dict) -> None:
        kind, content = msg["header"]["msg_type"], msg["content"]
        if kind == "comm_open" and str(content.get("data", {}).get("state", {}).get("_key", "")).startswith(
                "jointlang-view-"):
            self.views.add(content["comm_id"])
            self.send("comm_msg", {"comm_id": content["comm_id"], "data": {"method": "custom",
                                                                           "content": {"type": "model"}}})
        elif kind == "comm_msg" and content.get("comm_id") in self.views:
            asked = content.get("data", {}).get("content", {})
            if content.get("data", {}).get("method") == "custom" and asked.get("type") == "run":
                self.send("comm_msg", {"comm_id": content["comm_id"], "data": {
                    "method": "custom", "content": {"type": "drawing", "id": asked.get("id")}}})

    async def cell(self, code: str, timeout: float) -> dict:
        """Run a cell; what came back: reply time, idle time, the IOPub messages, first frame time."""
        start = time.perf_counter()
        msg_id = self.execute(code)
        seen = {"reply": None, "idle": None, "messages": [], "first_frame": None}
        while seen["reply"] is None or seen["idle"] is None:
            frame = await asyncio.wait_for(self.ws.read_message(), timeout)
            if frame is None:
                raise RuntimeError("the kernel's websocket closed")
            msg = decode(frame)
            self.answer_as_a_page(msg)
            if msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            now = time.perf_counter() - start
            kind = msg["header"]["msg_type"]
            if kind == "execute_reply":
                seen["reply"] = now
                if msg["content"].get("status") != "ok":
                    seen["error"] = msg["content"].get("evalue", msg["content"].get("status"))
            elif kind == "status" and msg["content"]["execution_state"] == "idle":
                seen["idle"] = now
            else:
                seen["messages"].append(msg)
                if kind == "error":
                    seen["error"] = msg["content"].get("evalue")
                if is_frame(msg) and seen["first_frame"] is None:
                    seen["first_frame"] = now
        return seen


def is_frame(msg: dict) -> bool:
    """A live frame of the arm view: a custom comm message carrying meshcat commands."""
    if msg["header"]["msg_type"] != "comm_msg":
        return False
    data = msg["content"].get("data", {})
    return data.get("method") == "custom" and isinstance(data.get("content"), dict) \
        and data["content"].get("type") == "commands"


async def student_session(base: str, student: Student, start_gate: asyncio.Event, timeout: float) -> None:
    url = f"ws://127.0.0.1:{base.rsplit(':', 1)[1]}/user/{student.name}/api/kernels/{student.kernel}/channels"
    session = uuid.uuid4().hex
    try:  # the server answers once its kernel has replied to kernel_info: N kernels start at once
        ws = await websocket_connect(HTTPRequest(f"{url}?session_id={session}",
                                                 headers={"Authorization": f"token {student.token}"},
                                                 connect_timeout=timeout, request_timeout=timeout),
                                     max_message_size=64 * 1024 * 1024, subprotocols=[V1_PROTOCOL])
        if ws.selected_subprotocol != V1_PROTOCOL:
            raise RuntimeError(f"the server chose the protocol {ws.selected_subprotocol!r}, not {V1_PROTOCOL}")
    except Exception as exc:  # counted with the student's errors; the others go on
        student.errors.append(f"websocket: {type(exc).__name__}: {exc}")
        return
    channel = Channel(ws, session)
    try:
        await start_gate.wait()
        for code in ("%arm two_link_planar",):
            got = await channel.cell(code, timeout)
            if "error" in got:
                student.errors.append(f"{code}: {got['error']}")
        cpu_before = cpu_seconds([student.process])
        got = await channel.cell("%view", timeout)
        if "error" in got:
            student.errors.append(f"%view: {got['error']}")
        if student.process is not None:
            student.view_cpu_s = cpu_seconds([student.process]) - cpu_before
        student.view_s = got["idle"]
        student.view_models = sum(1 for m in got["messages"] if m["header"]["msg_type"] == "comm_open")
        got = await channel.cell("%speed 1", timeout)
        if "error" in got:
            student.errors.append(f"%speed 1: {got['error']}")
        got = await channel.cell(RUN, timeout)
        student.run_s = got["idle"]
        student.first_frame_s = got["first_frame"]
        student.frames = sum(1 for m in got["messages"] if is_frame(m))
        if "error" in got:
            student.errors.append(f"run: {got['error']}")
        for _ in range(TRIVIAL_CELLS):
            got = await channel.cell(TRIVIAL, timeout)
            student.round_trips.append(got["reply"])
            if "error" in got:
                student.errors.append(f"{TRIVIAL}: {got['error']}")
    except Exception as exc:  # noqa: BLE001 - a failed student is reported, the others go on
        student.errors.append(f"{type(exc).__name__}: {exc}")
    finally:
        ws.close()


# --- the reference: frames the kernel sends, over ZMQ ---------------------------------------------

def reference_frames() -> tuple[int, float]:
    """(frames of the paced run, a trivial cell's median round trip in s) on a kernel driven directly."""
    from jupyter_client.manager import start_new_kernel

    env = dict(os.environ, PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])),
               JUPYTER_PATH=str(REPO / "share" / "jupyter"))
    env.pop("JOINTLANG_SPEED", None)
    km, kc = start_new_kernel(kernel_name="jointlang", env=env, startup_timeout=120)

    def cell(code):
        start = time.perf_counter()
        msg_id = kc.execute(code)
        frames, reply = 0, None
        while True:
            msg = kc.get_iopub_msg(timeout=120)
            if msg["parent_header"].get("msg_id") != msg_id:
                continue
            if is_frame(msg):
                frames += 1
            if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
                break
        while reply is None:
            r = kc.get_shell_msg(timeout=120)
            if r["parent_header"].get("msg_id") == msg_id:
                reply = time.perf_counter() - start
        return frames, reply

    try:
        for code in ("%arm two_link_planar", "%view", "%speed 1"):
            cell(code)
        frames, _ = cell(RUN)
        trips = [cell(TRIVIAL)[1] for _ in range(TRIVIAL_CELLS)]
        return frames, statistics.median(trips)
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)


# --- one N ---------------------------------------------------------------------------------------

def wait_ready(hub: Hub, names: list[str], deadline: float) -> list[str]:
    """Wait for the servers; the names of those that failed to start."""
    pending = set(names)
    failed = []
    while pending and time.monotonic() < deadline:
        for name in sorted(pending):
            user = hub.api("GET", f"users/{name}")
            server = user.get("servers", {}).get("", {})
            if server.get("ready"):
                pending.discard(name)
            elif not user.get("pending") and not server:
                failed.append(name)
                pending.discard(name)
        time.sleep(1.0)
    return failed + sorted(pending)


async def settled(kernels: list[psutil.Process], timeout: float, window: float = 1.0) -> float:
    """Wait until every kernel has done what it does after it starts (its session, the viewer's
    libraries: see ``VIEWER_IMPORT_DELAY``), as the kernels of students who have opened the lesson's
    notebook have by the time they run it; the seconds it took (at most ``timeout``)."""
    start = time.monotonic()
    before = {k.pid: cpu_seconds([k]) for k in kernels}
    while time.monotonic() - start < min(timeout, 120.0):
        await asyncio.sleep(window)
        now = {k.pid: cpu_seconds([k]) for k in kernels}
        busy = [pid for pid in now if now[pid] - before[pid] > 0.02 * window]
        before = now
        if not busy:
            break
    return time.monotonic() - start


def measure(n: int, timeout: float, nodelay: bool = True) -> dict:
    """N students at once on a hub whose servers use JointLang's kernel websocket connection
    (``nodelay``) or jupyter_server's default one; the figures, stopping all it started."""
    deadline = time.monotonic() + timeout
    tmp = Path(tempfile.mkdtemp(prefix=f"jointlang-hubload-{n}-"))
    hub = Hub(tmp, os.urandom(16).hex(), nodelay)
    students = [Student(f"student{k:03d}") for k in range(n)]
    for s in students:
        (tmp / "home" / s.name).mkdir(parents=True)
    result: dict = {"students": n, "nodelay": nodelay, "kernels_restarted": []}
    try:
        hub.start(deadline)
        spawn_start = time.monotonic()
        for s in students:
            hub.api("POST", f"users/{s.name}")
            hub.api("POST", f"users/{s.name}/server")
        failed = wait_ready(hub, [s.name for s in students], deadline)
        result["spawn_s"] = time.monotonic() - spawn_start
        result["servers_failed_to_start"] = failed
        for s in students:
            if s.name in failed:
                continue
            s.token = hub.api("POST", f"users/{s.name}/tokens", {
                "note": "load benchmark", "expires_in": 3600, "scopes": [f"access:servers!user={s.name}"]})["token"]
            request = urllib.request.Request(f"{hub.base}/user/{s.name}/api/kernels", method="POST",
                                             data=json.dumps({"name": "jointlang"}).encode(),
                                             headers={"Authorization": f"token {s.token}"})
            with urllib.request.urlopen(request, timeout=120) as r:
                s.kernel = json.loads(r.read())["id"]
        active = [s for s in students if s.kernel]

        procs = hub.processes()
        for s in active:
            server = procs.get(f"user:{s.name}")
            s.process = kernel_process(server, s.kernel) if server is not None else None
        cpu_before = {k: sum(procs[k].cpu_times()[:2]) for k in ("hub", "proxy") if k in procs}
        student_cpu_before = {s.name: cpu_seconds(tree(procs[f"user:{s.name}"])) for s in active
                              if f"user:{s.name}" in procs}
        load_start = time.monotonic()

        async def everyone():
            gate = asyncio.Event()
            tasks = [asyncio.create_task(student_session(hub.base, s, gate, max(30.0, deadline - time.monotonic())))
                     for s in active]
            await asyncio.sleep(0.5)  # every websocket open before the first cell
            now = hub.processes()  # a kernel that lost a port at its start runs again in a new process
            for s in active:
                server = now.get(f"user:{s.name}")
                found = kernel_process(server, s.kernel) if server is not None else None
                if found is not None and s.process is not None and found.pid != s.process.pid:
                    result["kernels_restarted"].append(s.name)
                s.process = found or s.process
            result["settle_s"] = await settled([s.process for s in active if s.process is not None],
                                               deadline - time.monotonic())
            gate.set()
            await asyncio.wait_for(asyncio.gather(*tasks), max(10.0, deadline - time.monotonic()))

        asyncio.run(everyone())
        load_s = time.monotonic() - load_start
        procs = hub.processes()
        result["load_phase_s"] = load_s
        for k in ("hub", "proxy"):
            if k in procs and k in cpu_before:
                result[f"{k}_cpu_s"] = sum(procs[k].cpu_times()[:2]) - cpu_before[k]
        for s in active:
            server = procs.get(f"user:{s.name}")
            if server is not None:
                processes = tree(server)
                s.rss_mb = sum(p.memory_info().rss for p in processes if p.is_running()) / 2**20
                s.cpu_s = cpu_seconds(processes) - student_cpu_before.get(s.name, 0.0)
        dead_kernels = []
        for s in active:
            request = urllib.request.Request(f"{hub.base}/user/{s.name}/api/kernels/{s.kernel}",
                                             headers={"Authorization": f"token {s.token}"})
            try:
                with urllib.request.urlopen(request, timeout=60) as r:
                    if json.loads(r.read()).get("execution_state") == "dead":
                        dead_kernels.append(s.name)
            except OSError:
                dead_kernels.append(s.name)
        servers_dead = [s.name for s in active if f"user:{s.name}" not in procs]
        trips = [t for s in active for t in s.round_trips]
        result.update({
            "round_trip_ms": (1000 * statistics.median(trips), 1000 * percentile(trips, 0.95)) if trips else None,
            "view_s": (statistics.median([s.view_s for s in active]), max(s.view_s for s in active)) if active else None,
            "view_models": sorted({s.view_models for s in active}),
            "view_cpu_s": _median_max([s.view_cpu_s for s in active]),
            "kernel_processes_found": sum(1 for s in active if s.process is not None),
            "student_cpu_s": _median_max([s.cpu_s for s in active]),
            "run_s": (statistics.median([s.run_s for s in active]), max(s.run_s for s in active)) if active else None,
            "first_frame_s": _median_max([s.first_frame_s for s in active]),
            "frames_received": sorted({s.frames for s in active}),
            "rss_mb_per_student": (statistics.median([s.rss_mb for s in active]), max(s.rss_mb for s in active))
            if active else None,
            "dead_kernels": dead_kernels, "dead_servers": servers_dead,
            "errors": {s.name: s.errors for s in students if s.errors},
            "load_average": os.getloadavg(),
        })
        return result
    finally:
        hub.stop()
        if result.get("dead_kernels") or result.get("dead_servers") or result.get("errors"):
            # what the servers and their kernels said is in the hub's log: keep its end with the figures
            print("the hub's log, last lines:\n" + hub.log.read_text(errors="replace")[-20000:], file=sys.stderr)
        shutil.rmtree(tmp, ignore_errors=True)


def _median_max(values):
    present = [v for v in values if v is not None]
    return (statistics.median(present), max(present)) if present else None


def _pair(r: dict, key: str, fmt: str) -> str:
    v = r.get(key)
    return "–" if not v else f"{v[0]:{fmt}} / {v[1]:{fmt}}"


def table(results: list[dict], sent: int, direct_ms: float) -> str:
    """Every figure of every N, one row each."""
    rows = ["| students | round trip p50 / p95 (ms) | `%view` p50 / max (s) | `%view` kernel CPU p50 / max (s) "
            "| widget models | paced 3 s run p50 / max (s) | first frame p50 / max (s) | frames received / sent "
            "| memory per student p50 / max (MB) | CPU per student p50 / max (s) | hub / proxy CPU (s) "
            "| died, or a cell failed | load average |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for r in results:
        died = r["dead_kernels"] + r["dead_servers"] + r["servers_failed_to_start"]
        died += [f"{name} (a cell failed)" for name in r["errors"] if name not in died]
        frames = ",".join(str(f) for f in r["frames_received"])
        models = ",".join(str(m) for m in r["view_models"])
        rows.append(
            f"| {r['students']} | {_pair(r, 'round_trip_ms', '.0f')} | {_pair(r, 'view_s', '.1f')} "
            f"| {_pair(r, 'view_cpu_s', '.2f')} | {models} | {_pair(r, 'run_s', '.2f')} "
            f"| {_pair(r, 'first_frame_s', '.2f')} | {frames} / {sent} | {_pair(r, 'rss_mb_per_student', '.0f')} "
            f"| {_pair(r, 'student_cpu_s', '.1f')} "
            f"| {r.get('hub_cpu_s', float('nan')):.1f} / {r.get('proxy_cpu_s', float('nan')):.1f} "
            f"| {', '.join(died) or 'none'} | {' '.join(f'{x:.1f}' for x in r['load_average'])} |")
    rows.append(f"\nA trivial cell over the kernel's own ZMQ sockets (no server, no proxy): {direct_ms:.1f} ms; "
                f"the paced run sends {sent} frames. *CPU per student*: the student's server and kernel over the "
                "whole lesson above (`%arm`, `%view`, the paced run, 10 cells).")
    for r in results:
        if r.get("kernels_restarted"):
            rows.append(f"At N = {r['students']}, kernels the server restarted before the lesson (its log says why): "
                        f"{', '.join(r['kernels_restarted'])}.")
        for name, errors in r["errors"].items():
            rows.append(f"At N = {r['students']}, {name}: " + "; ".join(errors) + ".")
    settles = [f"{r['students']}: {r['settle_s']:.0f} s" for r in results if "settle_s" in r]
    if settles:
        rows.append("The lesson began once every kernel had done its start-up work (the seconds from the last "
                    "websocket opening, by N: " + ", ".join(settles) + ").")
    return "\n".join(rows)


def meets(r: dict) -> bool:
    """Whether a row keeps the delays a class is sized by: trivial-cell p95 and the slowest paced run."""
    return bool(r.get("round_trip_ms") and r.get("run_s") and r["round_trip_ms"][1] < TARGET_P95_MS
                and r["run_s"][1] < TARGET_RUN_S and not (r["dead_kernels"] or r["dead_servers"] or r["errors"]))


def sizing(results: list[dict], cores: int, memory_bytes: int) -> str:
    """Memory per student and students per core at the measured delays, and what a machine holds."""
    rows = [f"Sizing ({cores} cores, {memory_bytes / 2**30:.0f} GiB; targets: trivial-cell p95 under "
            f"{TARGET_P95_MS:.0f} ms and every paced 3 s run under {TARGET_RUN_S} s):\n",
            "| students at once | per core | p95 round trip (ms) | slowest paced run (s) | slowest `%view` (s) "
            "| memory, all students (GB) | targets |",
            "|---:|---:|---:|---:|---:|---:|---|"]
    for r in results:
        if not r.get("rss_mb_per_student"):
            continue
        total_gb = r["students"] * r["rss_mb_per_student"][0] / 1024
        rows.append(f"| {r['students']} | {r['students'] / cores:.1f} | {r['round_trip_ms'][1]:.0f} "
                    f"| {r['run_s'][1]:.2f} | {r['view_s'][1]:.1f} | {total_gb:.1f} "
                    f"| {'met' if meets(r) else 'missed'} |")
    measured = [r for r in results if r.get("rss_mb_per_student")]
    if not measured:
        return "\n".join(rows)
    per_student_mb = max(r["rss_mb_per_student"][0] for r in measured)
    ok = [r["students"] for r in measured if meets(r)]
    held = int(memory_bytes * 0.8 / 2**20 // per_student_mb)
    rows.append("")
    if ok:
        rows.append(f"- Students working at once per core, at these delays: **{max(ok) / cores:.1f}** "
                    f"(the largest N measured that met both targets, {max(ok)}, over {cores} cores); "
                    "a larger N was not measured or missed them.")
    else:
        rows.append("- No N measured met both targets: fewer students per core than the smallest N.")
    rows.append(f"- Memory per logged-in student (server + one kernel after a lesson): **{per_student_mb:.0f} MB**; "
                f"80 % of this machine's {memory_bytes / 2**30:.0f} GiB holds {held} students logged in, working "
                "or not (the idle culler below stops the servers of those who left).")
    return "\n".join(rows)


def culler(per_student_mb: float | None) -> str:
    """The jupyterhub-idle-culler service and the servers' own kernel culling to go with the sizing."""
    freed = f" (each culled server frees about {per_student_mb:.0f} MB)" if per_student_mb else ""
    return f"""Idle culling recommended{freed}: the hub's culler stops a server nobody used for an hour (a
lesson's pause keeps it), checked every 5 minutes, a few stops at a time so that stopping a
lab's servers at its end does not slow the hub; inside each server, a kernel idle for 30 minutes
and not connected to an open notebook is shut down (a student's second and third notebooks).

```python
# jupyterhub_config.py  (pip install jupyterhub-idle-culler)
import sys
c.JupyterHub.load_roles = [{{"name": "jupyterhub-idle-culler-role",
                            "scopes": ["list:users", "read:users:activity", "read:servers", "delete:servers"],
                            "services": ["jupyterhub-idle-culler-service"]}}]
c.JupyterHub.services = [{{"name": "jupyterhub-idle-culler-service",
                          "command": [sys.executable, "-m", "jupyterhub_idle_culler",
                                      "--timeout=3600", "--cull-every=300", "--concurrency=5"]}}]
c.Spawner.args.extend(["--MappingKernelManager.cull_idle_timeout=1800",
                      "--MappingKernelManager.cull_interval=300", "--MappingKernelManager.cull_connected=False"])
```"""


def nagle(default: dict, configured: dict) -> str:
    """One student on jupyter_server's default kernel websocket against JointLang's connection class."""
    def trip(r):
        return _pair(r, "round_trip_ms", ".0f")
    return ("One student, trivial-cell round trip p50 / p95 (ms): jupyter_server's default kernel websocket "
            f"(Nagle's algorithm on) {trip(default)}; with `c.ServerApp.kernel_websocket_connection_class = "
            f'"{NODELAY_CLASS}"` (the image\'s configuration, used above) {trip(configured)}.')


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--students", type=int, nargs="+", default=[1, 10, 20, 30])
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds at most per N")
    parser.add_argument("--cold-rounds", type=int, default=7,
                        help="rounds of the first-lesson comparison (0: leave it out)")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args(argv)
    if not shutil.which("configurable-http-proxy"):
        raise SystemExit("configurable-http-proxy is missing (npm install -g configurable-http-proxy)")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}", file=sys.stderr, flush=True)
    sent, direct = reference_frames()
    results = []
    for n in args.students:
        print(f"N = {n} ...", file=sys.stderr, flush=True)
        results.append(measure(n, args.timeout))
        print(json.dumps(results[-1]), file=sys.stderr, flush=True)
    print("N = 1, jupyter_server's default kernel websocket ...", file=sys.stderr, flush=True)
    default = measure(1, args.timeout, nodelay=False)
    configured = next((r for r in results if r["students"] == 1), None) or measure(1, args.timeout)
    cold = cold_start.measure(args.cold_rounds) if args.cold_rounds > 0 else None
    measured = [r["rss_mb_per_student"][0] for r in results if r.get("rss_mb_per_student")]
    print(table(results, sent, 1000 * direct))
    print()
    print(sizing(results, os.cpu_count() or 1, psutil.virtual_memory().total))
    print()
    print(culler(max(measured) if measured else None))
    print()
    print(nagle(default, configured))
    if cold is not None:
        print()
        print(cold_start.table(cold))
    print()
    print(targets(results, cold))
    if args.json:
        args.json.write_text(json.dumps({"frames_sent": sent, "direct_round_trip_ms": 1000 * direct,
                                         "results": results, "default_websocket": default, "cold_start": cold},
                                        indent=1))
    return 0


def targets(results: list[dict], cold: dict | None) -> str:
    """Each target against what was measured (its N = 20 row, or the nearest N measured)."""
    lines = ["Targets:"]
    if results:
        r = min(results, key=lambda r: abs(r["students"] - 20))
        at = f"N = {r['students']}"
        if r.get("round_trip_ms"):
            lines.append(f"- trivial-cell p95 under {TARGET_P95_MS:.0f} ms at {at}: {r['round_trip_ms'][1]:.0f} ms")
        if r.get("run_s"):
            lines.append(f"- every paced 3 s run under {TARGET_RUN_S} s at {at}: slowest {r['run_s'][1]:.2f} s")
        if r.get("view_cpu_s"):
            lines.append(f"- `%view` at most {TARGET_VIEW_CPU_S} s of kernel CPU with a handful of widget models: "
                         f"{r['view_cpu_s'][0]:.2f} s (median, {at}), "
                         f"{', '.join(str(m) for m in r['view_models'])} models")
    if cold is not None:
        gap = sum(cold["first, image cache"].values()) - sum(cold["returning"].values())
        lines.append(f"- a first lesson no slower than a returning one by more than {TARGET_COLD_S} s: "
                     f"{gap:+.2f} s with the image's shared cache, "
                     f"{sum(cold['first'].values()) - sum(cold['returning'].values()):+.2f} s without")
    return "\n".join(lines)


if __name__ == "__main__":
    sys.exit(main())
