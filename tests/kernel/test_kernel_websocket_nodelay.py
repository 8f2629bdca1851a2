"""jointlang_kernel/server.py on a real Jupyter server: with the image's configuration the kernel
websocket's socket has TCP_NODELAY set, with jupyter_server's default it does not, and cells answer
through it as through the default. The flag is read in the server process itself, from the
socket of the websocket the test opened (a config file records it after each connection)."""

from __future__ import annotations

import asyncio
import json
import os
import subprocess
import sys
import time
import urllib.request
import uuid
from pathlib import Path

import pytest
from tornado.httpclient import HTTPRequest
from tornado.websocket import websocket_connect

from jointlang_kernel.server import CLASS_NAME

pytestmark = [pytest.mark.slow, pytest.mark.timeout(300)]

REPO = Path(__file__).resolve().parents[2]
RECORDER = """
import socket
from traitlets import import_item

base = import_item({base!r})

class Recording(base):
    def connect(self):
        done = super().connect()
        sock = self.websocket_handler.ws_connection.stream.socket
        with open({record!r}, "a") as out:
            out.write(f"{{sock.getsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY)}}\\n")
        return done

c.ServerApp.kernel_websocket_connection_class = Recording
"""


def _free_port() -> int:
    import socket

    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


async def _cell(url: str, token: str, code: str) -> str:
    session = uuid.uuid4().hex
    ws = await websocket_connect(HTTPRequest(f"{url}?session_id={session}",
                                             headers={"Authorization": f"token {token}"}))
    try:
        msg_id = uuid.uuid4().hex
        ws.write_message(json.dumps({
            "header": {"msg_id": msg_id, "msg_type": "execute_request", "session": session, "username": "t",
                       "version": "5.3", "date": ""},
            "parent_header": {}, "metadata": {}, "channel": "shell", "buffers": [],
            "content": {"code": code, "silent": False, "store_history": False, "user_expressions": {},
                        "allow_stdin": False, "stop_on_error": True}}))
        out = ""
        while True:
            msg = json.loads(await asyncio.wait_for(ws.read_message(), 60))
            if msg.get("parent_header", {}).get("msg_id") != msg_id:
                continue
            if msg["msg_type"] == "stream":
                out += msg["content"]["text"]
            if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
                return out
    finally:
        ws.close()


def _nodelay_flags(tmp: Path, base: str) -> tuple[list[int], str]:
    """Start a server whose connection class is ``base`` (recorded), run a cell; (flags, output)."""
    config = tmp / "config"
    config.mkdir()
    record = tmp / "nodelay.txt"
    (config / "jupyter_server_config.py").write_text(RECORDER.format(base=base, record=str(record)))
    port, token = _free_port(), uuid.uuid4().hex
    env = dict(os.environ, JUPYTER_CONFIG_DIR=str(config), JUPYTER_RUNTIME_DIR=str(tmp / "runtime"),
               JUPYTER_PATH=str(REPO / "share" / "jupyter"), IPYTHONDIR=str(tmp / "ipython"),
               PYTHONPATH=os.pathsep.join(filter(None, [str(REPO), os.environ.get("PYTHONPATH")])))
    log = open(tmp / "server.log", "wb")
    server = subprocess.Popen([sys.executable, "-m", "jupyter_server", "--no-browser", "--ip=127.0.0.1",
                               f"--port={port}", f"--IdentityProvider.token={token}", "--allow-root",
                               f"--ServerApp.root_dir={tmp}"], env=env, stdout=log, stderr=subprocess.STDOUT)
    base_url = f"http://127.0.0.1:{port}"
    headers = {"Authorization": f"token {token}"}
    try:
        deadline = time.monotonic() + 120
        while True:
            try:
                with urllib.request.urlopen(urllib.request.Request(f"{base_url}/api/status", headers=headers),
                                            timeout=5):
                    break
            except OSError:
                assert server.poll() is None and time.monotonic() < deadline, (tmp / "server.log").read_text()
                time.sleep(0.5)
        request = urllib.request.Request(f"{base_url}/api/kernels", method="POST", headers=headers,
                                         data=json.dumps({"name": "jointlang"}).encode())
        with urllib.request.urlopen(request, timeout=120) as r:
            kernel = json.loads(r.read())["id"]
        output = asyncio.run(_cell(f"ws://127.0.0.1:{port}/api/kernels/{kernel}/channels", token,
                                   'printf("%d", 6 * 7);'))
        return [int(line) for line in record.read_text().split()], output
    finally:
        server.terminate()
        try:
            server.wait(30)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
        log.close()


def test_the_images_connection_class_sends_kernel_messages_without_nagles_delay(tmp_path):
    (tmp_path / "configured").mkdir()
    (tmp_path / "default").mkdir()
    flags, output = _nodelay_flags(tmp_path / "configured", CLASS_NAME)
    assert output == "42" and flags and all(flags)
    default = "jupyter_server.services.kernels.connection.channels.ZMQChannelsWebsocketConnection"
    flags, output = _nodelay_flags(tmp_path / "default", default)
    assert output == "42" and flags and not any(flags)
