"""Start JupyterLab on loopback and drive it with Debian's Chromium through Playwright.

Used by the browser test of the arm view.  Nothing is downloaded: Chromium is
the system one (``shutil.which("chromium")``), JupyterLab runs with a token on a
random free port in a temporary root, and both are always stopped at the end.
"""

from __future__ import annotations

import io
import json
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from contextlib import contextmanager
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

CHROMIUM_FLAGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--use-angle=swiftshader",
    "--enable-unsafe-swiftshader",
]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def wait_for_kernel(page, *, idle: bool = False, timeout: float = 90.0) -> None:
    """Wait until the open notebook (JupyterLab or Notebook 7) has its kernel (and, with ``idle``,
    until that kernel is idle)."""
    page.wait_for_function(
        "window.jupyterapp && window.jupyterapp.shell.currentWidget"
        " && window.jupyterapp.shell.currentWidget.sessionContext"
        " && window.jupyterapp.shell.currentWidget.sessionContext.session"
        " && window.jupyterapp.shell.currentWidget.sessionContext.session.kernel"
        + (" && window.jupyterapp.shell.currentWidget.sessionContext.session.kernel.status === 'idle'" if idle else ""),
        timeout=timeout * 1000,
    )


def notebook_json(cells: list[str], kernel: str, language: str) -> str:
    """A notebook (nbformat 4) with one code cell per source string."""
    return json.dumps(
        {
            "nbformat": 4,
            "nbformat_minor": 5,
            "metadata": {
                "kernelspec": {"name": kernel, "display_name": kernel, "language": language},
                "language_info": {"name": language},
            },
            "cells": [
                {"cell_type": "code", "id": f"cell{i}", "metadata": {}, "source": src, "outputs": [],
                 "execution_count": None}
                for i, src in enumerate(cells)
            ],
        },
        indent=1,
    )


class Lab:
    """A running JupyterLab server (see :func:`jupyterlab`)."""

    def __init__(self, root: Path, port: int, token: str, proc: subprocess.Popen, log: Path) -> None:
        self.root, self.port, self.token, self.proc, self.log = root, port, token, proc, log

    def url(self, path: str) -> str:
        return f"http://127.0.0.1:{self.port}/{path.lstrip('/')}?token={self.token}"


@contextmanager
def jupyterlab(timeout: float = 60.0):
    """Run JupyterLab (token set, no browser, temporary root and settings) until the block ends."""
    tmp = Path(tempfile.mkdtemp(prefix="jointlang-lab-"))
    root = tmp / "root"
    root.mkdir()
    port = free_port()
    token = os.urandom(12).hex()
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(p for p in [str(REPO), env.get("PYTHONPATH", "")] if p)
    env["JUPYTER_PATH"] = os.pathsep.join(p for p in [str(REPO / "share" / "jupyter"), env.get("JUPYTER_PATH", "")] if p)
    env["JUPYTER_RUNTIME_DIR"] = str(tmp / "runtime")
    env["JUPYTER_CONFIG_DIR"] = str(tmp / "config")
    env["JUPYTERLAB_SETTINGS_DIR"] = str(tmp / "settings")
    env["JUPYTERLAB_WORKSPACES_DIR"] = str(tmp / "workspaces")
    # the notebooks choose their pacing with %speed (CI's JOINTLANG_SPEED=max would force it)
    env.pop("JOINTLANG_SPEED", None)
    notification = tmp / "settings" / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings"
    notification.parent.mkdir(parents=True)
    notification.write_text(json.dumps({"fetchNews": "false", "checkForUpdates": False}))
    log = tmp / "lab.log"
    cmd = [
        sys.executable, "-m", "jupyterlab",
        "--no-browser", "--ip=127.0.0.1", f"--port={port}", "--port-retries=0",
        f"--IdentityProvider.token={token}", f"--ServerApp.root_dir={root}",
        "--LabApp.expose_app_in_browser=True",
        "--JupyterNotebookApp.expose_app_in_browser=True",
        "--LabApp.news_url=",
        "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        "--LabApp.extension_manager=readonly",
    ]
    if hasattr(os, "geteuid") and os.geteuid() == 0:
        cmd.append("--allow-root")
    with open(log, "wb") as out:
        proc = subprocess.Popen(cmd, cwd=root, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    lab = Lab(root, port, token, proc, log)
    try:
        deadline = time.monotonic() + timeout
        while True:
            if proc.poll() is not None:
                raise RuntimeError("JupyterLab exited early:\n" + log.read_text(errors="replace")[-3000:])
            try:
                with urllib.request.urlopen(lab.url("api/status"), timeout=2) as r:
                    if r.status == 200:
                        break
            except OSError:
                pass
            if time.monotonic() > deadline:
                raise RuntimeError("JupyterLab did not start:\n" + log.read_text(errors="replace")[-3000:])
            time.sleep(0.3)
        yield lab
    finally:
        stop_process_group(proc)
        shutil.rmtree(tmp, ignore_errors=True)


def stop_process_group(proc: subprocess.Popen, grace: float = 10.0) -> None:
    """Stop a server started in its own process group (JupyterLab and its kernels, a hub with its
    proxy and single-user servers): SIGTERM, then SIGKILL after ``grace`` seconds."""
    if proc.poll() is not None:
        return
    try:
        os.killpg(proc.pid, signal.SIGTERM)
        proc.wait(timeout=grace)
    except (ProcessLookupError, subprocess.TimeoutExpired):
        try:
            os.killpg(proc.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
        proc.wait(timeout=5)


@contextmanager
def chromium_page(chromium: str, *, width: int = 1280, height: int = 1000):
    """A Playwright page in Debian's Chromium with a fresh profile; closed at the end."""
    from playwright.sync_api import sync_playwright

    profile = tempfile.mkdtemp(prefix="jointlang-chromium-")
    try:
        with sync_playwright() as pw:
            context = pw.chromium.launch_persistent_context(
                profile,
                executable_path=chromium,
                headless=True,
                args=[f for f in CHROMIUM_FLAGS if f != "--headless"],
                viewport={"width": width, "height": height},
                accept_downloads=False,
            )
            try:
                page = context.pages[0] if context.pages else context.new_page()
                page.set_default_timeout(60_000)
                yield page
            finally:
                context.close()
    finally:
        shutil.rmtree(profile, ignore_errors=True)


def png_pixels(png: bytes):
    """The RGB pixels of a PNG screenshot as a numpy array (H, W, 3)."""
    import numpy as np
    from PIL import Image

    return np.asarray(Image.open(io.BytesIO(png)).convert("RGB"), dtype=np.int16)


def arm_pixels(png: bytes) -> int:
    """How many pixels show the arm's orange links (the background is a blue gradient)."""
    import numpy as np

    px = png_pixels(png)
    r, g, b = px[..., 0], px[..., 1], px[..., 2]
    return int(np.count_nonzero((r > 170) & (g > 60) & (g < 200) & (b < 110)))


def changed_pixels(a: bytes, b: bytes) -> int:
    """How many pixels differ clearly between two screenshots of the same size."""
    import numpy as np

    pa, pb = png_pixels(a), png_pixels(b)
    assert pa.shape == pb.shape
    return int(np.count_nonzero(np.abs(pa - pb).max(axis=-1) > 48))
