"""The README's first set-up command ends by starting JupyterLab on the course notebooks; it must
start for root (a container, where JupyterLab refuses root without ``--allow-root``) and for any
other user. Its last step is run as written, as root and as the unprivileged ``nobody``."""

import os
import re
import shlex
import shutil
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "viewer"))
from lab_harness import free_port, stop_process_group  # noqa: E402

REPO = Path(__file__).resolve().parents[2]
NOBODY = 65534

pytestmark = [pytest.mark.slow, pytest.mark.release,
              pytest.mark.skipif(not hasattr(os, "geteuid") or os.geteuid() != 0, reason="needs root to run as both")]


def _lab_step() -> list[str]:
    section = re.search(r"## Set up\n(.*?)\n## ", (REPO / "README.md").read_text(), re.S).group(1)
    first = re.findall(r"```sh\n(.*?)```", section, re.S)[0]
    command = " ".join(line for line in first.splitlines() if not line.startswith("#"))
    step = command.split(" && ")[-1].strip()
    assert step.startswith("jupyter lab ")
    return shlex.split(step)


def _start(argv: list[str], tmp: Path, uid: int | None) -> tuple[subprocess.Popen, int, str, Path]:
    port, token = free_port(), os.urandom(12).hex()
    home = tmp / "home"  # tmp itself: a folder in /tmp that every user can reach (pytest's is root's only)
    home.mkdir()
    env = {k: v for k, v in os.environ.items() if not k.startswith(("JUPYTER", "IPYTHON"))}
    env.update(HOME=str(home), JUPYTER_CONFIG_DIR=str(home / ".jupyter"), JUPYTER_RUNTIME_DIR=str(home / "runtime"),
               JUPYTERLAB_WORKSPACES_DIR=str(home / "workspaces"), JUPYTERLAB_SETTINGS_DIR=str(home / "settings"))
    prefix, command = [], [shutil.which(argv[0]), *argv[1:]]
    if uid is not None:
        os.chown(home, uid, uid)
        prefix = ["setpriv", f"--reuid={uid}", f"--regid={uid}", "--clear-groups"]
        # `jupyter lab` is `python -m jupyterlab`; started so, because here the interpreter lives in
        # root's home, where another user may run it but not through a script's #! line
        assert argv[:2] == ["jupyter", "lab"]
        command = [sys.executable, "-m", "jupyterlab", *argv[2:]]
    argv = [*command, "--no-browser", "--ip=127.0.0.1", f"--port={port}", "--port-retries=0",
            f"--IdentityProvider.token={token}", "--LabApp.news_url=",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate"]
    log = tmp / "lab.log"
    with open(log, "wb") as out:
        proc = subprocess.Popen(prefix + argv, cwd=REPO, env=env, stdout=out, stderr=subprocess.STDOUT,
                                start_new_session=True)
    return proc, port, token, log


def _answers(proc, port, token, log, timeout=90.0) -> str:
    """The notebook folder's listing once the server answers (JupyterLab's contents API)."""
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if proc.poll() is not None:
            raise AssertionError("JupyterLab exited:\n" + log.read_text(errors="replace")[-3000:])
        try:
            with urllib.request.urlopen(f"http://127.0.0.1:{port}/api/contents?token={token}", timeout=3) as r:
                return r.read().decode()
        except OSError:
            time.sleep(0.5)
    raise AssertionError("JupyterLab did not answer:\n" + log.read_text(errors="replace")[-3000:])


@pytest.fixture
def tmp():
    folder = Path(tempfile.mkdtemp(prefix="jointlang-readme-lab-"))
    folder.chmod(0o755)
    yield folder
    shutil.rmtree(folder, ignore_errors=True)


@pytest.mark.parametrize("uid", [None, NOBODY], ids=["root", "nobody"])
def test_the_readme_lab_command_starts_jupyterlab(uid, tmp):
    proc, port, token, log = _start(_lab_step(), tmp, uid)
    try:
        listing = _answers(proc, port, token, log)
    finally:
        stop_process_group(proc)
    assert '"03_simple_trajectory.ipynb"' in listing  # the server's root is notebooks/assignments/


def test_without_allow_root_jupyterlab_refuses_root(tmp):
    """Why the flag is in the README's command."""
    argv = [word for word in _lab_step() if word != "--allow-root"]
    proc, _port, _token, log = _start(argv, tmp, None)
    try:
        proc.wait(timeout=90)
    finally:
        stop_process_group(proc)
    assert proc.returncode != 0
    assert "--allow-root" in log.read_text(errors="replace")
