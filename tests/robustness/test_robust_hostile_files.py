"""Hostile files, over a real kernel and the real CLI: paths that lead out of the working folder,
symbolic links, a full disk, devices, FIFOs, a sparse 10 GB file, TOML nested 100,000 deep, an
arm of 10,000 joints, a link 1e308 long, a local file named like a shipped arm.

Each refusal must be a JointLang error naming the file (never a Python traceback), nothing may be
written outside the working folder, the old file stays on a failed write, and the session goes on
(the next cell ``printf("alive")`` prints).  The CLI exits 1 for a bad arm, scene or output file
and 2 for a program file it cannot read, as the README's CLI section says.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest
from disks import small_disk
from kernel_client import run
from reliability import record

pytestmark = [pytest.mark.slow, pytest.mark.faults]

REPO = Path(__file__).resolve().parents[2]
JOINT = "[[joints]]\ntheta = 0\nd = 0\na = {a}\nalpha = 0\n"
ARM_HEAD = 'name = "{name}"\nlength_unit = "cm"\n'
JOINTLANG_ERRORS = {"JointLangError", "JointLangRuntimeError", "ArmModelError"}
STATS = {"probes": 0, "jointlang errors": 0, "alive after": 0}


def _arm(name: str, joints: int = 1, a: str = "10") -> str:
    return ARM_HEAD.format(name=name) + JOINT.format(a=a) * joints


@pytest.fixture(scope="module")
def place(tmp_path_factory):
    """work/ (the kernel's folder, with the hostile files), outside/, home/ (the kernel's HOME)."""
    base = tmp_path_factory.mktemp("hostile")
    work, outside, home = base / "work", base / "outside", base / "home"
    for folder in (work, outside, home):
        folder.mkdir()
    (outside / "victim.html").write_text("the instructor's page")
    (work / "page.html").symlink_to(outside / "victim.html")
    (work / "linked").symlink_to(outside, target_is_directory=True)
    os.mkfifo(work / "pipe.toml")
    with open(work / "big.toml", "wb") as fh:
        fh.truncate(10 * 1024 ** 3)                      # sparse: 10 GB long, no blocks
    (work / "deep.toml").write_text("x = " + "[" * 100_000 + "]" * 100_000 + "\n")
    (work / "many.toml").write_text(_arm("many", joints=10_000))
    (work / "crowd.toml").write_text("[[obstacles]]\nx = 300\ny = 300\nw = 1\nl = 1\nh = 1\n" * 40_000)
    (work / "huge.toml").write_text(_arm("huge", joints=2, a="1e308"))
    (work / "two_link_planar").write_text(_arm("impostor", joints=3))
    (work / "two_link_planar.toml").write_text(_arm("impostor", joints=3))
    (work / "prog.jc").write_text('PushJointPoly(1, [10], 1.0); StartTimer(); printf("ran\\n");\n')
    return base


@pytest.fixture(scope="module")
def kernel(place):
    km, kc = _start_in(place / "work", place)
    yield kc
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def _start_in(work: Path, base: Path):
    """A kernel working in ``work`` whose HOME, caches and history are under ``base``."""
    import kernels

    return kernels.start("jointlang", work, base / ".ipython", OPENBLAS_NUM_THREADS="1",
                         HOME=str(base / "home"), XDG_CACHE_HOME=str(base / "cache"), MPLCONFIGDIR=str(base / "mpl"))


def _tree(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


def _refused(kc, cell: str, *expected: str) -> None:
    """``cell`` fails with a JointLang error containing ``expected``, no Python traceback and no
    stderr; the next cell works."""
    STATS["probes"] += 1
    reply = run(kc, cell, timeout=120)
    assert reply.status == "error", (cell, reply)
    assert reply.ename in JOINTLANG_ERRORS, (cell, reply.ename, reply.traceback)
    assert "Traceback (most recent call last)" not in reply.traceback and reply.stderr == "", reply
    for text in expected:
        assert text in reply.traceback, (cell, reply.traceback)
    STATS["jointlang errors"] += 1
    alive = run(kc, 'printf("alive");')
    assert (alive.status, alive.stdout) == ("ok", "alive"), (cell, alive)
    STATS["alive after"] += 1


@pytest.mark.parametrize("where", ["ABS/outside/x.html", "../outside/x.html", "~/x.html", "../outside/new/x.html",
                                   "linked/x.html", "linked/new/x.html", "page.html"])
def test_export_html_outside_the_working_folder_is_refused(kernel, place, where):
    where = where.replace("ABS", str(place))
    _refused(kernel, f"%export html {where}", where)
    assert _tree(place / "outside") == ["victim.html"]
    assert (place / "outside" / "victim.html").read_text() == "the instructor's page"
    assert [p for p in _tree(place / "home") if not p.startswith(".")] == []


def test_export_m_follows_the_same_rule(kernel, place):
    assert run(kernel, "PushJointPoly(1, [10], 0.5); StartTimer();").status == "ok"
    for where in (f"{place}/outside/x.m", "../outside/x.m", "linked/x.m", "~/x.m"):
        _refused(kernel, f"%export m {where}", where)
        _refused(kernel, f'ExportM("{where}");', where)
    assert _tree(place / "outside") == ["victim.html"]


@pytest.mark.parametrize("cell, expected", [
    ("%scene /dev/zero", "'/dev/zero' is a device, not a regular file"),
    ("%scene pipe.toml", "scene file 'pipe.toml' is a FIFO, not a regular file"),
    ("%scene linked", "scene file 'linked' is a folder, not a regular file"),
    ("%scene big.toml", "scene file 'big.toml' is larger than the limit of 4 MB"),
    ("%scene crowd.toml", "the scene has 40000 objects and obstacles, more than the limit of 256"),
    ("%scene deep.toml", "error: the TOML is nested more than 8 levels deep\n    1 | %scene deep.toml"),
    ("%arm /dev/zero", "is a device"),
    ("%arm big.toml", "arm file 'big.toml' is larger than the limit of 4 MB"),
    ("%arm deep.toml", "nested more than 8 levels deep"),
    ("%arm many.toml", "field 'joints' has 10000 joints, more than the limit of 32"),
    ("%arm huge.toml", "joint 1: field 'a' must be at most 1e+06 in size, got 1e+308"),
])
def test_a_hostile_arm_or_scene_file_is_refused_and_the_arm_still_runs(kernel, cell, expected):
    _refused(kernel, cell, expected)
    reply = run(kernel, 'PushJointPoly(1, [10], 0.5); StartTimer(); Wait(0.5); printf("%d %g\\n", NumJoints(), GetTime());')
    assert (reply.status, reply.stdout, reply.stderr) == ("ok", "2 0.5\n", ""), reply


def test_a_local_file_named_like_a_shipped_arm_does_not_replace_it(kernel):
    reply = run(kernel, "%arm two_link_planar")
    assert reply.status == "ok"
    assert reply.stdout.splitlines() == [
        "arm 'two_link_planar' loaded: 2 joints (revolute, revolute), at home",
        "note: 'two_link_planar' is the shipped arm, not the file 'two_link_planar' in this folder; "
        "to load that file write %arm ./two_link_planar"]
    assert run(kernel, "NumJoints()").result == "2"
    reply = run(kernel, "%arm two_link_planar.toml")
    assert reply.stdout.splitlines()[1] == (
        "note: 'two_link_planar.toml' is the shipped arm, not the file 'two_link_planar.toml' in this folder; "
        "to load that file write %arm ./two_link_planar.toml")
    assert run(kernel, "NumJoints()").result == "2"
    assert run(kernel, "%arm ./two_link_planar").stdout.startswith("arm 'impostor' loaded: 3 joints")
    assert run(kernel, "%arm ./two_link_planar.toml").stdout.startswith("arm 'impostor' loaded: 3 joints")
    assert run(kernel, "%arm two_link_planar").status == "ok"


def test_exports_on_a_full_disk_keep_the_old_files(tmp_path):
    """The kernel works in a real 8 MB tmpfs; the disk is filled, then the run and the page are
    exported again (ExportM and %export html)."""
    with small_disk(tmp_path / "disk", "8m") as disk:
        (tmp_path / "home").mkdir()
        km, kc = _start_in(disk, tmp_path)
        try:
            assert run(kc, 'PushJointPoly(1, [10], 1.0); ExportM("run.m"); StartTimer();').status == "ok"
            assert run(kc, "%export html page.html").status == "ok"
            old, old_m = (disk / "page.html").read_bytes(), (disk / "run.m").read_bytes()
            assert len(old) > 100_000
            with open(disk / "filler", "wb") as fh:   # all but 8 KB of what is left
                free = os.statvfs(disk).f_bavail * os.statvfs(disk).f_frsize
                fh.write(b"\0" * max(0, free - 8192))
            STATS["probes"] += 2
            reply = run(kc, 'PushJointPoly(1, [-5], 20.0); ExportM("run.m"); StartTimer();')
            assert reply.status == "error" and reply.ename in JOINTLANG_ERRORS, reply
            assert "error: cannot write 'run.m': No space left on device" in reply.traceback
            assert 'ExportM("run.m")' in reply.traceback              # located at the call
            assert run(kc, 'printf("alive");').stdout == "alive"     # the disk is still full
            STATS["alive after"] += 1
            reply = run(kc, "%export html page.html")
            assert reply.status == "error" and reply.ename in JOINTLANG_ERRORS, reply
            assert "cannot write 'page.html': No space left on device" in reply.traceback
            STATS["jointlang errors"] += 2
            kept = (disk / "page.html").read_bytes() == old and (disk / "run.m").read_bytes() == old_m
            STATS["full disk"] = "old files kept byte for byte" if kept else "old files lost"
            assert kept and sorted(os.listdir(disk)) == ["filler", "page.html", "run.m"]
            (disk / "filler").unlink()
            assert run(kc, 'printf("alive");').stdout == "alive"
            STATS["alive after"] += 1
            assert run(kc, "%export html page.html").status == "ok"
            assert (disk / "page.html").read_bytes() != old        # the new run replaces it now
        finally:
            kc.stop_channels()
            km.shutdown_kernel(now=True)


CLI_PROBES = [
    (["run", "/dev/zero"], 2, "jointlang: error: the program file '/dev/zero' is a device, not a regular file"),
    (["run", "pipe.toml"], 2, "is a FIFO, not a regular file"),
    (["run", "big.toml"], 2, "is larger than the limit of 4 MB"),
    (["run", "linked"], 2, "is a folder, not a regular file"),
    (["run", "prog.jc", "--arm", "many.toml"], 1, "more than the limit of 32"),
    (["run", "prog.jc", "--arm", "huge.toml"], 1, "field 'a' must be at most 1e+06 in size"),
    (["run", "prog.jc", "--arm", "deep.toml"], 1, "nested more than 8 levels deep"),
    (["run", "prog.jc", "--scene", "/dev/zero"], 1, "is a device"),
    (["run", "prog.jc", "--scene", "big.toml"], 1, "larger than the limit"),
    (["run", "prog.jc", "--plot", "ABS/outside/x.png"], 1, "may only write inside the working directory"),
    (["run", "prog.jc", "--plot", "../outside/x.png"], 1, "may only write inside the working directory"),
    (["run", "prog.jc", "--trace", "linked/x.png"], 1, "symbolic link"),
    (["run", "prog.jc", "--export-m", "../outside/x.m"], 1, "may only write inside the working directory"),
    (["run", "prog.jc", "--export-m", "linked/x.m"], 1, "symbolic link"),
]


@pytest.mark.parametrize("args, status, expected", CLI_PROBES, ids=[" ".join(a[1:]) for a, _, _ in CLI_PROBES])
def test_the_cli_refuses_hostile_files_with_its_exit_status(place, args, status, expected):
    args = [a.replace("ABS", str(place)) for a in args]
    proc = subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", *args], cwd=place / "work",
                          capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(REPO), "HOME": str(place / "home")})
    assert proc.returncode == status, proc
    assert "Traceback" not in proc.stderr and "Warning" not in proc.stderr and expected in proc.stderr, proc.stderr
    assert _tree(place / "outside") == ["victim.html"]
    STATS.setdefault("cli probes", 0)
    STATS["cli probes"] += 1


def test_the_cli_runs_the_shipped_arm_beside_a_file_of_its_name_and_says_so(place):
    proc = subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", "run", "prog.jc", "--arm", "two_link_planar"],
                          cwd=place / "work", capture_output=True, text=True, timeout=120,
                          env={**os.environ, "PYTHONPATH": str(REPO), "HOME": str(place / "home")})
    assert (proc.returncode, proc.stdout) == (0, "ran\n"), proc
    assert proc.stderr == ("jointlang: note: --arm two_link_planar is the shipped arm, not the file 'two_link_planar' "
                           "in this folder; to use that file write --arm ./two_link_planar\n")


def test_zz_record_the_figures(place):
    """Runs last in this file: the counts of what was tried and what happened."""
    record("hostile files", "kernel probes (paths out, links, devices, FIFOs, 10 GB, deep TOML, 10,000 joints, 40,000 obstacles, 1e308, full disk)",
           STATS["probes"])
    record("hostile files", "kernel probes refused with a JointLang error, no traceback", STATS["jointlang errors"])
    record("hostile files", "kernel probes after which the next cell ran", STATS["alive after"])
    record("hostile files", "CLI probes with the documented exit status, no traceback", STATS.get("cli probes", 0))
    record("hostile files", "full disk (8 MB tmpfs) during ExportM and %export html", STATS.get("full disk", "not run"))
    outside = [p for p in _tree(place / "outside") if p != "victim.html"]
    record("hostile files", "files written outside the working folder", len(outside))
    assert outside == []
