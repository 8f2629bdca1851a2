"""The arm view on a real JupyterHub: a student logs in, opens a notebook through the hub's proxy, and it moves.

Starts ``jupyterhub`` (PyPI) with ``configurable-http-proxy`` (npm, on Debian's
``nodejs``), the dummy authenticator and the simple local-process spawner, all on
127.0.0.1 with random free ports in a temporary folder.  Chromium logs in as
``student``, the hub spawns the single-user JupyterLab, the test opens
``/user/student/lab/tree/arm.ipynb`` through the proxy, runs ``%arm``, ``%view``
and a paced program, and checks from screenshots taken during the run that the
canvas shows the arm and moves.  The single-user server gets only what a user
image would have: the installed packages and the ``jointlang`` kernelspec (here
the worktree's code through ``PYTHONPATH`` and its ``share/jupyter``).  In CI
(CI=true) a missing part fails the test; elsewhere it is skipped (tests/support/tools.py).
"""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import pytest
from artifacts import artifacts
from tools import needed

from lab_harness import (REPO, arm_pixels, changed_pixels, chromium_page, free_port, notebook_json, stop_process_group,
                         wait_for_kernel)

pytestmark = [pytest.mark.timeout(420), pytest.mark.slow, pytest.mark.hub]

ARTIFACTS = artifacts("hub")
USER = "student"
CELLS = [
    "%arm two_link_planar\n%speed 0.5\n%view",
    "Trace(1);\nmatrix c1 = [0; 60; -20];\nmatrix c2 = [0; -120; 40];\n"
    "PushJointPoly(1, c1, 3);\nPushJointPoly(2, c2, 3);\nStartTimer();",
]


def _hub_config(tmp: Path, port: int, hub_port: int, api_port: int) -> str:
    home = tmp / "home" / "{username}"
    env = {
        "PYTHONPATH": str(REPO),
        "JUPYTER_PATH": str(REPO / "share" / "jupyter"),
        "JUPYTERLAB_SETTINGS_DIR": str(tmp / "lab-settings"),
        "JUPYTERLAB_WORKSPACES_DIR": str(tmp / "lab-workspaces"),
        "JUPYTER_CONFIG_DIR": str(tmp / "user-config"),
    }
    return f"""
c.JupyterHub.bind_url = "http://127.0.0.1:{port}"
c.JupyterHub.hub_bind_url = "http://127.0.0.1:{hub_port}"
c.ConfigurableHTTPProxy.api_url = "http://127.0.0.1:{api_port}"
c.ConfigurableHTTPProxy.pid_file = {str(tmp / "proxy.pid")!r}
c.JupyterHub.db_url = {"sqlite:///" + str(tmp / "hub.sqlite")!r}
c.JupyterHub.cookie_secret_file = {str(tmp / "cookie_secret")!r}
c.JupyterHub.pid_file = {str(tmp / "hub.pid")!r}
c.JupyterHub.authenticator_class = "dummy"
c.Authenticator.allow_all = True
c.JupyterHub.spawner_class = "simple"
c.SimpleLocalProcessSpawner.home_dir_template = {str(home)!r}
c.Spawner.cmd = [{sys.executable!r}, "-m", "jupyterhub.singleuser"]
c.Spawner.default_url = "/lab"
c.Spawner.ip = "127.0.0.1"
c.Spawner.args = ["--allow-root"]
c.Spawner.environment = {env!r}
c.Spawner.start_timeout = 180
c.Spawner.http_timeout = 180
"""


def _run(page, index: int) -> None:
    page.evaluate(
        """(i) => { const panel = window.jupyterapp.shell.currentWidget;
                    panel.content.activeCellIndex = i;
                    window.jupyterapp.commands.execute('notebook:run-cell'); }""",
        index,
    )


def test_a_student_on_jupyterhub_sees_the_arm_move(tmp_path_factory):
    chromium = needed("chromium")
    needed("configurable-http-proxy")
    needed("jupyterhub", shutil.which("jupyterhub") or _module("jupyterhub"))
    started = time.monotonic()
    tmp = Path(tempfile.mkdtemp(prefix="jointlang-hub-"))
    port, hub_port, api_port = free_port(), free_port(), free_port()
    (tmp / "jupyterhub_config.py").write_text(_hub_config(tmp, port, hub_port, api_port))
    # the test reads JupyterLab's state through window.jupyterapp; no news or update checks
    (tmp / "user-config").mkdir()
    (tmp / "user-config" / "jupyter_server_config.json").write_text(json.dumps({"LabApp": {
        "expose_app_in_browser": True, "news_url": "",
        "check_for_updates_class": "jupyterlab.NeverCheckForUpdate"}}))
    home = tmp / "home" / USER
    home.mkdir(parents=True)
    (home / "arm.ipynb").write_text(notebook_json(CELLS, "jointlang", "jointlang"))
    env = dict(os.environ)
    env.pop("JOINTLANG_SPEED", None)  # the notebook paces its run with %speed
    log = tmp / "hub.log"
    with open(log, "wb") as out:
        hub = subprocess.Popen([sys.executable, "-m", "jupyterhub", "-f", str(tmp / "jupyterhub_config.py")],
                               cwd=tmp, env=env, stdout=out, stderr=subprocess.STDOUT, start_new_session=True)
    base = f"http://127.0.0.1:{port}"
    try:
        deadline = time.monotonic() + 90
        while True:
            assert hub.poll() is None, "JupyterHub exited early:\n" + log.read_text(errors="replace")[-4000:]
            try:
                with urllib.request.urlopen(f"{base}/hub/api", timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            assert time.monotonic() < deadline, "JupyterHub did not start:\n" + log.read_text(errors="replace")[-4000:]
            time.sleep(0.5)

        with chromium_page(chromium) as page:
            errors: list[str] = []
            page.on("pageerror", lambda exc: errors.append(str(exc)))
            page.goto(f"{base}/hub/login")
            page.fill("input[name=username]", USER)
            page.fill("input[name=password]", "any password")
            page.click("#login_submit")
            page.wait_for_url(f"{base}/user/{USER}/**", timeout=180_000)
            page.goto(f"{base}/user/{USER}/lab/tree/arm.ipynb")
            wait_for_kernel(page, idle=True, timeout=120)
            assert page.evaluate(
                "window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.name") == "jointlang"

            _run(page, 0)
            page.wait_for_selector(".jointlang-arm-view canvas", timeout=90_000)
            page.wait_for_function("!document.querySelector('.jointlang-arm-view-status')", timeout=90_000)
            wait_for_kernel(page, idle=True, timeout=120)
            _run(page, 1)
            page.wait_for_function(
                "window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === 'busy'",
                timeout=30_000)
            box = page.locator(".jointlang-arm-view-box").first
            shots = []
            for _ in range(3):
                page.wait_for_timeout(700)
                shots.append(box.screenshot())
            ARTIFACTS.mkdir(parents=True, exist_ok=True)
            (ARTIFACTS / "hub-view-during-run.png").write_bytes(shots[1])
            assert page.url.startswith(f"{base}/user/{USER}/"), "the notebook was not served through the hub's proxy"
            assert all(arm_pixels(s) > 400 for s in shots), "the arm is missing from the canvas on the hub"
            assert all(changed_pixels(a, b) > 300 for a, b in zip(shots, shots[1:])), "no frames during the run"
            wait_for_kernel(page, idle=True, timeout=120)
            assert not errors, f"page errors: {errors}"
        print(f"JupyterHub test: {time.monotonic() - started:.1f} s")
    finally:
        stop_process_group(hub, grace=20.0)
        shutil.rmtree(tmp, ignore_errors=True)


def _module(name: str) -> bool:
    import importlib.util

    return importlib.util.find_spec(name) is not None
