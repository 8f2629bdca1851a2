"""A term is pinned by a git tag: the tag is the version of the sdist and the wheel that
``python -m build`` makes (hatch-vcs), both pass ``twine check --strict``, their metadata is complete,
and the wheel installs with its dependencies from the registry into a fresh virtual environment
whose own ``jointlang`` kernel runs the README's first program."""

import email
import re
import shutil
import subprocess
import sys
import tarfile
import tomllib
import zipfile
from pathlib import Path

import pytest

from release_support import REPO, build, fresh_venv, git, probe_kernel, run_in, tree_copy

pytestmark = [pytest.mark.slow, pytest.mark.release, pytest.mark.timeout(1200)]
TAG, VERSION = "v9.8.7", "9.8.7"  # a version no real release has, tagged in a copy of this tree


@pytest.fixture(scope="module")
def tagged(tmp_path_factory) -> Path:
    src = tree_copy(tmp_path_factory.mktemp("tagged") / "jointlang")
    git(src, "tag", "-a", TAG, "-m", "a release")
    return src


@pytest.fixture(scope="module")
def dist(tagged, tmp_path_factory) -> dict[str, Path]:
    """sdist first, then the wheel built from the sdist (no git metadata there): ``python -m build``."""
    files = build(tagged, tmp_path_factory.mktemp("dist"))
    return {("wheel" if f.suffix == ".whl" else "sdist"): f for f in files}


def _wheel_metadata(wheel: Path) -> email.message.Message:
    with zipfile.ZipFile(wheel) as archive:
        (name,) = [n for n in archive.namelist() if n.endswith(".dist-info/METADATA")]
        return email.message_from_bytes(archive.read(name))


def _wheel_version_file(wheel: Path) -> str:
    with zipfile.ZipFile(wheel) as archive:
        return archive.read("jointlang_kernel/_version.py").decode()


def test_the_tag_names_the_sdist_the_wheel_and_the_package_version(dist):
    assert dist["sdist"].name == f"jointlang-{VERSION}.tar.gz"
    assert dist["wheel"].name == f"jointlang-{VERSION}-py3-none-any.whl"
    assert _wheel_metadata(dist["wheel"])["Version"] == VERSION
    assert _wheel_version_file(dist["wheel"]) == f"__version__ = {VERSION!r}\n"
    with tarfile.open(dist["sdist"]) as sdist:
        pkg_info = email.message_from_bytes(sdist.extractfile(f"jointlang-{VERSION}/PKG-INFO").read())
    assert pkg_info["Version"] == VERSION


def test_twine_check_strict_accepts_the_sdist_and_the_wheel(dist):
    proc = subprocess.run([sys.executable, "-m", "twine", "check", "--strict", str(dist["sdist"]), str(dist["wheel"])],
                          capture_output=True, text=True, timeout=120)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert proc.stdout.count("PASSED") == 2


def test_the_metadata_names_licence_pythons_and_entry_points(dist):
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    meta = _wheel_metadata(dist["wheel"])
    assert meta["License-Expression"] == "BSD-3-Clause"
    assert meta["License-File"] == "LICENSE"
    assert meta["Requires-Python"] == project["requires-python"] == ">=3.11"  # tomllib, in 3.11 on
    assert meta["Description-Content-Type"] == "text/markdown"
    classifiers = meta.get_all("Classifier")
    pythons = sorted(int(c.rsplit(".", 1)[1]) for c in classifiers if re.fullmatch(r"Programming Language :: Python :: 3\.\d+", c))
    assert pythons[0] == 11 and pythons == list(range(11, pythons[-1] + 1))  # from the oldest supported, no gap
    assert "License :: OSI Approved :: BSD License" not in classifiers  # the licence expression says it
    with zipfile.ZipFile(dist["wheel"]) as archive:
        names = archive.namelist()
        (licence,) = [n for n in names if n.endswith(".dist-info/licenses/LICENSE")]
        assert archive.read(licence) == (REPO / "LICENSE").read_bytes()
        (entry_points,) = [n for n in names if n.endswith(".dist-info/entry_points.txt")]
        entries = archive.read(entry_points).decode()
    assert "BSD 3-Clause License" in (REPO / "LICENSE").read_text()
    assert "jointlang = jointlang_kernel.cli:main" in entries
    assert f"jointlang-{VERSION}.data/data/share/jupyter/kernels/jointlang/kernel.json" in names
    with tarfile.open(dist["sdist"]) as sdist:
        held = set(sdist.getnames())
    for name in ("LICENSE", "CHANGELOG.md", "README.md", "pyproject.toml", "constraints.txt", "binder/postBuild"):
        assert f"jointlang-{VERSION}/{name}" in held


def _dev_version_of(version: str, next_release: str, distance: int, src: Path) -> bool:
    """``version`` is ``NEXT.devDISTANCE+gHASH`` with HASH an abbreviation of ``src``'s HEAD."""
    found = re.fullmatch(rf"{re.escape(next_release)}\.dev{distance}\+g([0-9a-f]{{7,}})", version)
    return bool(found) and git(src, "rev-parse", "HEAD").startswith(found.group(1))


def test_a_commit_after_the_tag_builds_as_the_next_development_version(tmp_path):
    src = tree_copy(tmp_path / "after", history=False)
    git(src, "init", "-q")
    git(src, "add", "-A")
    git(src, "commit", "-q", "-m", "released")
    git(src, "tag", "-a", TAG, "-m", "a release")
    (src / "CHANGELOG.md").write_text((src / "CHANGELOG.md").read_text() + "\n- one more change\n")
    git(src, "commit", "-q", "-am", "after the release")
    (wheel,) = build(src, tmp_path / "dist", "--wheel")
    assert _dev_version_of(_wheel_metadata(wheel)["Version"], "9.8.8", 1, src)


def test_a_clone_without_tags_and_a_tree_without_git_both_build(tmp_path):
    """CI clones may carry no tags; an archive of the sources has no git metadata at all."""
    untagged = tree_copy(tmp_path / "untagged")
    (wheel,) = build(untagged, tmp_path / "dist-untagged", "--wheel")
    assert _dev_version_of(_wheel_metadata(wheel)["Version"], "0.1", 1, untagged)
    bare = tree_copy(tmp_path / "bare", history=False)
    (wheel,) = build(bare, tmp_path / "dist-bare", "--wheel")
    assert _wheel_metadata(wheel)["Version"] == "0.0"


def test_the_readme_lines_install_the_wheel_into_a_fresh_python_whose_kernel_runs_the_first_program(
        dist, tmp_path):
    """The README's two lines for a Python notebook, typed into IPython in a fresh virtual
    environment beside the built wheel: ``%pip`` brings the wheel's dependencies from the registry
    (nothing else comes over the network), the magics work at once, the kernelspec lands in the
    environment's own share/, and that kernel, the installed package, runs the README's program."""
    env = fresh_venv(tmp_path / "venv")
    run_in(env, ["python", "-m", "pip", "install", "-c", str(REPO / "constraints.txt"), "ipython"], tmp_path)
    folder = tmp_path / "notebook"
    folder.mkdir()
    shutil.copy(dist["wheel"], folder)
    readme = (REPO / "README.md").read_text()
    section = re.search(r"## In a Python notebook \(Colab, VS Code\)\n(.*?)\n## ", readme, re.S).group(1)
    (block,) = re.findall(r"```\n(.*?)```", section, re.S)
    script = (
        "from IPython.core.interactiveshell import InteractiveShell\n"
        "ip = InteractiveShell.instance()\n"
        f"for line in {block.splitlines()!r}:\n"
        "    name, _, arg = line[1:].partition(' ')\n"
        "    ip.run_line_magic(name, arg)\n"
        "ip.run_cell_magic('jointlang', '', 'matrix A = [1 2; 3 4];\\nprintf(\"%g\\\\n\", A[2, 1]);')\n"
        "import jointlang_kernel\n"
        "print(jointlang_kernel.__version__, jointlang_kernel.__file__)\n"
    )
    out = run_in(env, ["python", "-c", script], folder, tmp_path).splitlines()
    assert out[-2] == "3"
    version, where = out[-1].split()
    assert version == VERSION and where.startswith(str(env))

    program = re.search(r"## A first program\n.*?```c\n(.*?)```", readme, re.S).group(1)
    said = probe_kernel(env, ["%arm two_link_planar", program], tmp_path)
    assert Path(said["spec_dir"]) == env / "share" / "jupyter" / "kernels" / "jointlang"
    assert said["version"] == VERSION
    arm, first = said["results"]
    assert arm["errors"] == [] and first["errors"] == []
    assert first["stdout"] == "joints at 89.9 and 90.1 deg, hand at (-34.9, 35.0) cm, t = 3.0 s\n"
    assert "image/png" in first["shown"]  # Plot() drew with the environment's matplotlib
