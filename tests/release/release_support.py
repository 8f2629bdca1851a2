"""What the release tests share: this tree copied into a git repository of its own (so a test can
tag it, commit to it or drop its history without touching the checkout), fresh virtual
environments, and the kernel probe run by an installed environment's Python."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
import venv
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
PROBE = Path(__file__).resolve().parent / "kernel_probe.py"
GIT_USER = ["-c", "user.name=JointLang release test", "-c", "user.email=release-test@localhost"]


def git(cwd: Path, *args: str) -> str:
    proc = subprocess.run(["git", *GIT_USER, *args], cwd=cwd, capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stderr
    return proc.stdout


def tree_copy(dest: Path, history: bool = True) -> Path:
    """The checkout's files as they are now (tracked and new ones, not the ignored), in ``dest``,
    committed once into a new repository when ``history``."""
    names = git(REPO, "ls-files", "-z", "--cached", "--others", "--exclude-standard").split("\0")
    for name in filter(None, names):
        src = REPO / name
        if src.is_file():  # a tracked file deleted in the work tree is not copied
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(src, dest / name)
    if history:
        git(dest, "init", "-q")
        git(dest, "add", "-A")
        git(dest, "commit", "-q", "-m", "the tree under test")
    return dest


def build(src: Path, outdir: Path, *flags: str) -> list[Path]:
    """``python -m build`` without isolation (this environment has hatchling and hatch-vcs)."""
    proc = subprocess.run([sys.executable, "-m", "build", "--no-isolation", *flags, "--outdir", str(outdir), str(src)],
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return sorted(outdir.iterdir())


def clean_env(venv_dir: Path, scratch: Path) -> dict[str, str]:
    """The environment without this checkout on the path, ``venv_dir``'s bin first, and Jupyter's
    and IPython's per-user folders in ``scratch`` (so only what the environment installed is found)."""
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV", "PYTHONHOME", "JUPYTER_PATH")}
    env["PATH"] = os.pathsep.join([str(venv_dir / "bin"), env.get("PATH", "")])
    env["VIRTUAL_ENV"] = str(venv_dir)
    for name, folder in (("JUPYTER_CONFIG_DIR", "config"), ("JUPYTER_DATA_DIR", "data"),
                         ("JUPYTER_RUNTIME_DIR", "runtime"), ("IPYTHONDIR", "ipython")):
        env[name] = str(scratch / ".user" / folder)
    return env


def fresh_venv(path: Path) -> Path:
    venv.EnvBuilder(with_pip=True, clear=True).create(path)
    return path


def run_in(venv_dir: Path, args: list[str], cwd: Path, scratch: Path | None = None, timeout: float = 1200) -> str:
    """Run ``args`` in ``cwd`` with ``venv_dir``'s bin first on PATH (per-user folders in ``scratch``,
    else ``cwd``); its stdout."""
    env = clean_env(venv_dir, scratch or cwd)
    proc = subprocess.run(args, cwd=cwd, env=env, capture_output=True, text=True, timeout=timeout)
    assert proc.returncode == 0, f"{args}: exit {proc.returncode}\n{proc.stdout[-4000:]}\n{proc.stderr[-4000:]}"
    return proc.stdout


def probe_kernel(venv_dir: Path, cells: list[str], cwd: Path) -> dict:
    """Start the environment's own ``jointlang`` kernel, run ``cells``: what it said (kernel_probe.py)."""
    env = clean_env(venv_dir, cwd)
    env["JOINTLANG_SPEED"] = "max"
    proc = subprocess.run([str(venv_dir / "bin" / "python"), str(PROBE)], input=json.dumps(cells), cwd=cwd, env=env,
                          capture_output=True, text=True, timeout=600)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return json.loads(proc.stdout.splitlines()[-1])
