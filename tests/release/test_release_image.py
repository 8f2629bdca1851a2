"""The image recipe: binder/ in repo2docker's format, and a Dockerfile that takes the same steps
(apt.txt, requirements.txt, postBuild) for a JupyterHub single-user image. Docker cannot run here,
so the slow test takes the recipe's steps itself in a fresh virtual environment, reading them from
the files, and then runs a program in the kernel that environment installed."""

import json
import re
import shutil
import subprocess
import tomllib
from pathlib import Path

import pytest

from release_support import REPO, clean_env, fresh_venv, git, probe_kernel, run_in, tree_copy

BINDER = REPO / "binder"


def _lines(path: Path) -> list[str]:
    """The lines of a requirements or apt file as pip and repo2docker read them: no comments, no blanks."""
    return [line for line in (raw.partition("#")[0].strip() for raw in path.read_text().splitlines()) if line]


def _pins() -> dict[str, str]:
    pins = {}
    for line in _lines(REPO / "constraints.txt"):
        name, _, version = line.partition("==")
        assert version, f"constraints.txt: {line!r} is not NAME==VERSION"
        pins[re.sub(r"[-_.]+", "-", name).lower()] = version
    return pins


def _name(requirement: str) -> str:
    return re.sub(r"[-_.]+", "-", re.match(r"[A-Za-z0-9._-]+", requirement).group()).lower()


def _dockerfile() -> list[tuple[str, str]]:
    """(instruction, arguments) of the Dockerfile, continuation lines joined."""
    text = re.sub(r"\\\n", " ", (REPO / "Dockerfile").read_text())
    steps = []
    for line in text.splitlines():
        line = line.strip()
        if line and not line.startswith("#"):
            word, _, rest = line.partition(" ")
            steps.append((word.upper(), rest.strip()))
    return steps


def test_the_dockerfile_takes_binders_steps_on_binders_python():
    steps = _dockerfile()
    (base,) = [args for word, args in steps if word == "FROM"]
    runtime = (BINDER / "runtime.txt").read_text().strip()
    assert re.fullmatch(r"python-3\.\d+", runtime)
    assert base.startswith(f"python:{runtime.removeprefix('python-')}-")
    runs = " ".join(args for word, args in steps if word == "RUN")
    copies = [args for word, args in steps if word == "COPY"]
    assert "binder/apt.txt /tmp/apt.txt" in copies and "/tmp/apt.txt" in runs
    assert "pip install -r binder/requirements.txt" in runs
    assert "bash binder/postBuild" in runs
    assert runs.index("pip install -r binder/requirements.txt") < runs.index("bash binder/postBuild")
    (user,) = [args for word, args in steps if word == "USER"]
    assert user not in ("root", "0")  # a hub's single-user server runs as the student
    (cmd,) = [args for word, args in steps if word == "CMD"]
    assert cmd == '["jupyterhub-singleuser"]'
    assert ".git" not in _lines(REPO / ".dockerignore")  # the version comes from the tags


def test_every_requirement_of_the_image_is_pinned_by_the_constraints():
    lines = _lines(BINDER / "requirements.txt")
    constraint_lines = [line for line in lines if line.startswith("-c")]
    assert [(BINDER / line.split(None, 1)[1]).resolve() for line in constraint_lines] == [REPO / "constraints.txt"]
    pins = _pins()
    named = [line for line in lines if not line.startswith("-") and line != "."]
    assert "." in lines  # JointLang itself, from the repository the image is built from
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    for requirement in named + project["dependencies"]:
        assert _name(requirement) in pins, f"{requirement} is not pinned in constraints.txt"
    assert {"jupyterlab", "jupyterhub", "nbgrader"} <= {_name(r) for r in named}
    assert "jointlang" not in pins


@pytest.mark.skipif(shutil.which("apt-cache") is None, reason="apt-cache (Debian) is not here")
def test_apt_txt_names_debian_packages():
    packages = _lines(BINDER / "apt.txt")
    assert packages
    for package in packages:
        proc = subprocess.run(["apt-cache", "show", package], capture_output=True, text=True, timeout=60)
        assert proc.returncode == 0 and f"Package: {package}" in proc.stdout, f"apt.txt: {package} is not a Debian package"


@pytest.mark.slow
@pytest.mark.release
@pytest.mark.timeout(1800)  # the whole image's packages from the registry
def test_the_recipe_installs_into_a_fresh_venv_whose_kernel_runs_a_program(tmp_path):
    src = tree_copy(tmp_path / "repo")
    git(src, "tag", "-a", "v9.8.7", "-m", "the term's release")
    env = fresh_venv(tmp_path / "venv")
    scratch = tmp_path / "home"
    scratch.mkdir()
    # repo2docker's steps, in its order and from the repository's root: requirements, then postBuild
    run_in(env, ["pip", "install", "-r", "binder/requirements.txt"], src, scratch)
    run_in(env, [str(src / "binder" / "postBuild")], src, scratch)

    listed = json.loads(run_in(env, ["pip", "list", "--format=json"], scratch, scratch))
    installed = {_name(p["name"]): p["version"] for p in listed if _name(p["name"]) not in ("pip", "setuptools")}
    pins = _pins()
    assert installed.pop("jointlang") == "9.8.7"
    different = {name: (version, pins.get(name)) for name, version in installed.items() if pins.get(name) != version}
    assert different == {}, "installed versions outside the known-good set"

    page_config = json.loads((env / "etc" / "jupyter" / "labconfig" / "page_config.json").read_text())
    instructors = {"@jupyter/nbgrader:formgrader", "@jupyter/nbgrader:create-assignment"}
    assert {k for k, v in page_config["disabledExtensions"].items() if v} == instructors
    assert {k for k, v in page_config["lockedExtensions"].items() if v} == instructors
    server = subprocess.run(["jupyter", "server", "extension", "list"], cwd=scratch, capture_output=True, text=True,
                            timeout=300, env=clean_env(env, scratch))
    listing = re.sub(r"\x1b\[[0-9;]*m", "", server.stdout + server.stderr)
    assert "nbgrader.server_extensions.formgrader disabled" in listing, listing
    for students in ("assignment_list", "course_list", "validate_assignment"):
        assert f"nbgrader.server_extensions.{students} enabled" in listing, listing
    assert run_in(env, ["jupyterhub-singleuser", "--version"], scratch, scratch).strip()
    shared = env / "share" / "jointlang" / "cache"  # what a first kernel would otherwise build for itself
    assert list(shared.glob("grammar-*.lark")) and list((shared / "matplotlib").glob("fontlist-v*.json"))
    server_config = json.loads((env / "etc" / "jupyter" / "jupyter_server_config.json").read_text())
    assert server_config["ServerApp"]["kernel_websocket_connection_class"] == \
        "jointlang_kernel.server.NoDelayKernelWebsocketConnection"
    assert server_config["KernelManager"]["cache_ports"] is False  # a restart picks new ports

    said = probe_kernel(env, ["%arm two_link_planar",
                              "matrix A = [2 1; 1 3];\nmatrix x = A \\ [3; 5];\n"
                              "SetJointAngle(1, 30);\nprintf(\"%.1f %.1f %.1f\\n\", x[1,1], x[2,1], GetJointAngle(1));"],
                        scratch)
    assert Path(said["spec_dir"]) == env / "share" / "jupyter" / "kernels" / "jointlang"
    assert said["version"] == "9.8.7"
    assert [r["errors"] for r in said["results"]] == [[], []]
    assert said["results"][1]["stdout"] == "0.8 1.4 30.0\n"  # 2x + y = 3, x + 3y = 5 by hand
