"""A JupyterHub under a class's load: N students at once, measured from outside.

Starts ``jupyterhub`` with ``configurable-http-proxy``, the dummy authenticator and the simple
local-process spawner on 127.0.0.1 (the configuration of ``tests/hub``), creates N students through
the hub's REST API with a token of its own, spawns their servers, takes a token per student, and
starts one ``jointlang`` kernel per student. Then every student at once, over the kernel websocket
through the proxy (protocol-level clients, no browser), runs ``%arm``, ``%view`` (its widget models
arrive over the websocket), ``%speed 1``, a paced 3 s run and 10 trivial cells. Reported per N:

- a trivial cell's round trip (request sent to reply received), median and p95 over all students;
- the ``%view`` cell's time and widget models opened;
- the paced run's cell time, and the time from sending it to its first frame at the client;
- frames received against frames sent: the kernel's frames are deterministic in simulated time,
  so "sent" is counted on a reference kernel driven over its own ZMQ sockets (no server, no proxy);
- memory per student (RSS of the single-user server and its kernel) and the hub's and the proxy's
  CPU seconds over the load phase;
- any kernel or server that died.

Bounded: every wait has a deadline and ``--timeout`` bounds each N; everything it started is
stopped (the hub's process group, then any single-user server or kernel still alive, by pid).
Run from the repository root: ``python benchmarks/hub/run.py [--students 1 10 30]``.
The figures depend on what else the machine runs: the load average is printed with them.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import statistics
import struct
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
from tornado.websocket import websocket_connect

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "tests" / "viewer"))
sys.path.insert(0, str(REPO / "tests" / "hub"))
from lab_harness import free_port, stop_process_group  # noqa: E402
from test_hub_jupyterhub import _hub_config  # noqa: E402  (the hub configuration the hub test uses)

RUN = ("Trace(1);\nmatrix c1 = [0; 20; -20/3];\nmatrix c2 = [0; -40; 40/3];\n"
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
    view_models: int = 0
    run_s: float = 0.0
    first_frame_s: float | None = None
    frames: int = 0
    errors: list[str] = field(default_factory=list)
    rss_mb: float = 0.0


def percentile(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return ordered[min(len(ordered) - 1, max(0, round(q * (len(ordered) - 1))))]


# --- the hub -------------------------------------------------------------------------------------

class Hub:
    def __init__(self, tmp: Path, token: str) -> None:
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
        (tmp / "user-config" / "jupyter_server_config.json").write_text(json.dumps({"LabApp": {
            "news_url": "", "check_for_updates_class": "jupyterlab.NeverCheckForUpdate"}}))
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

def decode(frame) -> dict:
    """A kernel message from the server's websocket (JSON text, or binary with buffers)."""
    if isinstance(frame, str):
        return json.loads(frame)
    (count,) = struct.unpack("!I", frame[:4])
    offsets = struct.unpack(f"!{count}I", frame[4:4 + 4 * count])
    end = offsets[1] if count > 1 else len(frame)
    return json.loads(frame[offsets[0]:end])


class Channel:
    def __init__(self, ws, session: str) -> None:
        self.ws, self.session = ws, session

    def execute(self, code: str) -> str:
        msg_id = uuid.uuid4().hex
        self.ws.write_message(json.dumps({
            "header": {"msg_id": msg_id, "msg_type": "execute_request", "session": self.session,
                       "username": "student", "version": "5.3", "date": ""},
            "parent_header": {}, "metadata": {}, "channel": "shell", "buffers": [],
            "content": {"code": code, "silent": False, "store_history": True, "user_expressions": {},
                        "allow_stdin": False, "stop_on_error": True}}))
        return msg_id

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
    ws = await websocket_connect(HTTPRequest(f"{url}?session_id={session}",
                                             headers={"Authorization": f"token {student.token}"}),
                                 max_message_size=64 * 1024 * 1024)
    channel = Channel(ws, session)
    try:
        await start_gate.wait()
        for code in ("%arm two_link_planar",):
            got = await channel.cell(code, timeout)
            if "error" in got:
                student.errors.append(f"{code}: {got['error']}")
        got = await channel.cell("%view", timeout)
        student.view_s = got["idle"]
        student.view_models = sum(1 for m in got["messages"] if m["header"]["msg_type"] == "comm_open")
        await channel.cell("%speed 1", timeout)
        got = await channel.cell(RUN, timeout)
        student.run_s = got["idle"]
        student.first_frame_s = got["first_frame"]
        student.frames = sum(1 for m in got["messages"] if is_frame(m))
        if "error" in got:
            student.errors.append(f"run: {got['error']}")
        for _ in range(TRIVIAL_CELLS):
            got = await channel.cell(TRIVIAL, timeout)
            student.round_trips.append(got["reply"])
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


def measure(n: int, timeout: float) -> dict:
    deadline = time.monotonic() + timeout
    tmp = Path(tempfile.mkdtemp(prefix=f"jointlang-hubload-{n}-"))
    hub = Hub(tmp, os.urandom(16).hex())
    students = [Student(f"student{k:03d}") for k in range(n)]
    for s in students:
        (tmp / "home" / s.name).mkdir(parents=True)
    result: dict = {"students": n}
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
        cpu_before = {k: sum(procs[k].cpu_times()[:2]) for k in ("hub", "proxy") if k in procs}
        load_start = time.monotonic()

        async def everyone():
            gate = asyncio.Event()
            tasks = [asyncio.create_task(student_session(hub.base, s, gate, max(30.0, deadline - time.monotonic())))
                     for s in active]
            await asyncio.sleep(0.5)  # every websocket open before the first cell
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
                tree = [server, *server.children(recursive=True)]
                s.rss_mb = sum(p.memory_info().rss for p in tree if p.is_running()) / 2**20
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
        shutil.rmtree(tmp, ignore_errors=True)


def _median_max(values):
    present = [v for v in values if v is not None]
    return (statistics.median(present), max(present)) if present else None


def table(results: list[dict], sent: int, direct_ms: float) -> str:
    rows = ["| students | round trip p50 / p95 (ms) | %view p50 / max (s) | paced 3 s run p50 / max (s) "
            "| first frame p50 / max (s) | frames received / sent | memory per student p50 / max (MB) "
            "| hub / proxy CPU (s) | died | load average |",
            "|---:|---:|---:|---:|---:|---:|---:|---:|---|---|"]
    for r in results:
        def pair(key, fmt):
            v = r.get(key)
            return "–" if not v else f"{v[0]:{fmt}} / {v[1]:{fmt}}"
        died = r["dead_kernels"] + r["dead_servers"] + r["servers_failed_to_start"]
        frames = ",".join(str(f) for f in r["frames_received"])
        rows.append(
            f"| {r['students']} | {pair('round_trip_ms', '.0f')} | {pair('view_s', '.1f')} | {pair('run_s', '.2f')} "
            f"| {pair('first_frame_s', '.2f')} | {frames} / {sent} | {pair('rss_mb_per_student', '.0f')} "
            f"| {r.get('hub_cpu_s', float('nan')):.1f} / {r.get('proxy_cpu_s', float('nan')):.1f} "
            f"| {', '.join(died) or 'none'} | {' '.join(f'{x:.1f}' for x in r['load_average'])} |")
    rows.append(f"\nA trivial cell over the kernel's own ZMQ sockets (no server, no proxy): {direct_ms:.1f} ms; "
                f"the paced run sends {sent} frames.")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--students", type=int, nargs="+", default=[1, 10, 30])
    parser.add_argument("--timeout", type=float, default=900.0, help="seconds at most per N")
    parser.add_argument("--json", type=Path, help="also write the figures here")
    args = parser.parse_args(argv)
    if not shutil.which("configurable-http-proxy"):
        raise SystemExit("configurable-http-proxy is missing (npm install -g configurable-http-proxy)")
    print(f"load average before: {' '.join(f'{x:.2f}' for x in os.getloadavg())}", flush=True)
    sent, direct = reference_frames()
    results = []
    for n in args.students:
        print(f"N = {n} ...", flush=True)
        results.append(measure(n, args.timeout))
        print(json.dumps(results[-1]), flush=True)
    print(table(results, sent, 1000 * direct))
    if args.json:
        args.json.write_text(json.dumps({"frames_sent": sent, "direct_round_trip_ms": 1000 * direct,
                                         "results": results}, indent=1))
    return 0


if __name__ == "__main__":
    sys.exit(main())
