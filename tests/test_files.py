"""The write rule and the read rule of jointlang_kernel/files.py, on real files, links, FIFOs,
devices and a real full disk (a small tmpfs, where the test may mount one)."""

from __future__ import annotations

import errno
import os
import resource
import subprocess
import sys
from pathlib import Path

import pytest
from disks import small_disk

from jointlang_kernel import files
from jointlang_kernel.errors import ArmModelError, JointLangError, JointLangRuntimeError
from jointlang_kernel.files import MAX_READ_BYTES, load_toml, output_path, read_text, write_file
from jointlang_kernel.robot.models import load_arm, parse_arm

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture
def work(tmp_path):
    """A working folder with a sibling folder 'outside' it."""
    (tmp_path / "work").mkdir()
    (tmp_path / "outside").mkdir()
    return tmp_path / "work"


def _tree(folder: Path) -> list[str]:
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*"))


# ---- the write rule ----------------------------------------------------------------------------

@pytest.mark.parametrize("name", ["/tmp/x.html", "../outside/x.html", "~/x.html", "a/../../outside/x.html",
                                  "../outside/new/x.html", "a/../.."])
def test_a_path_outside_the_working_folder_is_refused_and_nothing_is_made(work, name):
    with pytest.raises(JointLangRuntimeError, match="only write inside the working directory"):
        write_file(name, "page", work, what="%export html", make_folders=True)
    assert _tree(work.parent / "outside") == [] and _tree(work) == []


def test_a_symlinked_file_is_not_written_through(work):
    victim = work.parent / "outside" / "victim.html"
    victim.write_text("theirs")
    (work / "page.html").symlink_to(victim)
    with pytest.raises(JointLangRuntimeError, match="symbolic link.*'page.html'"):
        write_file("page.html", "mine", work)
    assert victim.read_text() == "theirs" and (work / "page.html").is_symlink()


def test_a_hard_link_to_a_file_outside_is_replaced_not_written_through(work):
    victim = work.parent / "outside" / "victim.m"
    victim.write_text("theirs")
    os.link(victim, work / "run.m")
    write_file("run.m", "mine", work)
    assert victim.read_text() == "theirs" and (work / "run.m").read_text() == "mine"


@pytest.mark.parametrize("link", ["out", "a/out"])
def test_a_symlinked_folder_on_the_way_is_refused_and_nothing_is_made_behind_it(work, link):
    (work / link).parent.mkdir(parents=True, exist_ok=True)
    (work / link).symlink_to(work.parent / "outside", target_is_directory=True)
    with pytest.raises(JointLangRuntimeError, match=f"symbolic link.*'{link}'"):
        write_file(f"{link}/new/x.m", "x", work, make_folders=True)
    assert _tree(work.parent / "outside") == []


def test_a_link_swapped_in_after_the_check_is_refused_by_the_descriptor_walk(work, monkeypatch):
    (work / "out").mkdir()
    checked = files.output_path

    def check_then_swap(name, workdir, what="JointLang"):
        rel = checked(name, workdir, what)
        (work / "out").rmdir()
        (work / "out").symlink_to(work.parent / "outside", target_is_directory=True)
        return rel

    monkeypatch.setattr(files, "output_path", check_then_swap)
    with pytest.raises(JointLangRuntimeError, match="symbolic link"):
        write_file("out/x.m", "x", work)
    assert _tree(work.parent / "outside") == []


def test_folders_are_made_inside_only_when_asked(work):
    with pytest.raises(JointLangRuntimeError, match="No such file or directory"):
        write_file("a/b/x.m", "x", work)
    assert write_file("a/b/x.m", "x", work, make_folders=True) == work.resolve() / "a" / "b" / "x.m"
    assert (work / "a" / "b" / "x.m").read_text() == "x"


def test_a_folder_or_a_fifo_where_the_file_should_be_is_refused(work):
    (work / "dir.m").mkdir()
    os.mkfifo(work / "pipe.m")
    with pytest.raises(JointLangRuntimeError, match="it is a folder"):
        write_file("dir.m", "x", work)
    with pytest.raises(JointLangRuntimeError, match="not a regular file"):
        write_file("pipe.m", "x", work)


def test_an_existing_file_keeps_its_mode_and_a_new_one_gets_the_umask(work):
    old = work / "old.m"
    old.write_text("old")
    old.chmod(0o640)
    write_file("old.m", "new", work)
    assert old.read_text() == "new" and old.stat().st_mode & 0o777 == 0o640
    mask = os.umask(0o027)
    try:
        write_file("new.m", "new", work)
    finally:
        os.umask(mask)
    assert (work / "new.m").stat().st_mode & 0o777 == 0o640


def test_a_write_that_fails_half_way_keeps_the_old_file_and_leaves_nothing(work, monkeypatch):
    """os.write fails with ENOSPC after the first 4 KB, in process (the full-disk path of the code)."""
    (work / "page.html").write_text("old page")
    real_write, written = os.write, []

    def write(fd, data):
        if sum(written) >= 4096:
            raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))
        written.append(real_write(fd, bytes(data[:4096])))
        return written[-1]

    monkeypatch.setattr(os, "write", write)
    with pytest.raises(JointLangRuntimeError, match="No space left on device"):
        write_file("page.html", "x" * 100_000, work)
    assert (work / "page.html").read_text() == "old page" and _tree(work) == ["page.html"]


def test_a_real_full_disk_keeps_the_old_file_and_leaves_no_temp_file(tmp_path):
    with small_disk(tmp_path / "disk", "256k") as disk:
        write_file("page.html", "old page", disk)
        with pytest.raises(JointLangRuntimeError, match="No space left on device"):
            write_file("page.html", b"x" * 1_000_000, disk)
        assert (disk / "page.html").read_text() == "old page" and _tree(disk) == ["page.html"]
        write_file("page.html", "new page", disk)           # the space came back: writes work again
        assert (disk / "page.html").read_text() == "new page"


def test_a_file_size_limit_is_a_clear_error_and_the_old_file_stays(work):
    """RLIMIT_FSIZE in a child process: the write fails with EFBIG (SIGXFSZ ignored, as Python does)."""
    (work / "run.m").write_text("old")
    script = ("import resource, sys; resource.setrlimit(resource.RLIMIT_FSIZE, (10000, 10000));"
              "from jointlang_kernel.files import write_file;"
              "from jointlang_kernel.errors import JointLangError\n"
              "try:\n    write_file('run.m', 'x' * 100000, sys.argv[1])\n"
              "except JointLangError as e:\n    print(e.message)\n")
    proc = subprocess.run([sys.executable, "-c", script, str(work)], capture_output=True, text=True,
                          cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)}, timeout=60)
    assert proc.stdout.strip() == "cannot write 'run.m': File too large", proc.stderr
    assert (work / "run.m").read_text() == "old" and _tree(work) == ["run.m"]
    assert resource.getrlimit(resource.RLIMIT_FSIZE)  # this process is not limited


def test_the_next_write_sweeps_temp_files_of_dead_writers_only(work):
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    (work / f".jointlang-{dead.pid}-00aa11.tmp").write_text("left by a kill")
    (work / f".jointlang-{os.getppid()}-00bb22.tmp").write_text("a live writer's")
    write_file("run.m", "x", work)
    assert _tree(work) == [f".jointlang-{os.getppid()}-00bb22.tmp", "run.m"]


def test_without_unnamed_files_a_named_temp_file_is_used_and_removed(work, monkeypatch):
    real_open = os.open

    def no_tmpfile(path, flags, *args, **kwargs):
        if flags & os.O_TMPFILE == os.O_TMPFILE:
            raise OSError(errno.EOPNOTSUPP, os.strerror(errno.EOPNOTSUPP))
        return real_open(path, flags, *args, **kwargs)

    monkeypatch.setattr(os, "open", no_tmpfile)
    (work / "run.m").write_text("old")
    write_file("run.m", "new", work)
    write_file("fresh.m", "new", work)
    assert _tree(work) == ["fresh.m", "run.m"] and (work / "run.m").read_text() == "new"


def test_output_path_is_the_clean_relative_name(work):
    assert output_path("./a/./b.m", work).as_posix() == "a/b.m"
    for bad in ("", "   ", ".", "a\0b"):
        with pytest.raises(JointLangRuntimeError):
            output_path(bad, work)


# ---- the read rule -----------------------------------------------------------------------------

def test_a_device_is_refused_without_reading_it():
    with pytest.raises(JointLangError, match="scene file '/dev/zero' is a device, not a regular file"):
        load_toml("/dev/zero", what="scene file")


def test_a_fifo_is_refused_without_waiting_for_a_writer(tmp_path):
    os.mkfifo(tmp_path / "scene.toml")
    with pytest.raises(JointLangError, match="is a FIFO, not a regular file"):
        read_text(tmp_path / "scene.toml", what="scene file")


def test_a_folder_is_refused(tmp_path):
    (tmp_path / "x.toml").mkdir()
    with pytest.raises(ArmModelError, match="is a folder, not a regular file"):
        load_arm(str(tmp_path / "x.toml"))


def test_a_sparse_10_gb_file_is_refused_by_its_size_without_reading_it(tmp_path):
    big = tmp_path / "big.toml"
    with open(big, "wb") as fh:
        fh.truncate(10 * 1024 ** 3)
    with pytest.raises(ArmModelError, match=r"arm file '.*big.toml' is larger than the limit of 4 MB"):
        load_arm(str(big))


def test_a_file_just_under_the_limit_is_read(tmp_path):
    text = tmp_path / "x.jc"
    text.write_text("/" * MAX_READ_BYTES)
    assert len(read_text(text)) == MAX_READ_BYTES
    text.write_text("/" * (MAX_READ_BYTES + 1))
    with pytest.raises(JointLangError, match="larger than the limit"):
        read_text(text)


def test_text_that_is_not_utf8_is_named_with_its_byte(tmp_path):
    (tmp_path / "x.toml").write_bytes(b"name = \"\xff\"")
    with pytest.raises(JointLangError, match=r"is not UTF-8 text \(byte 9 is 0xff\)"):
        read_text(tmp_path / "x.toml", what="scene file")


@pytest.mark.parametrize("depth", [9, 100_000])
def test_toml_nested_too_deep_is_an_arm_error(depth):
    with pytest.raises(ArmModelError, match="nested more than 8 levels deep"):
        parse_arm("x = " + "[" * depth + "]" * depth)


def test_ten_thousand_joints_are_refused_with_the_limit():
    joint = "[[joints]]\ntheta = 0\nd = 0\na = 1\nalpha = 0\n"
    with pytest.raises(ArmModelError, match="field 'joints' has 10000 joints, more than the limit of 32"):
        parse_arm('name = "big"\nlength_unit = "cm"\n' + joint * 10_000)
    assert parse_arm('name = "ok"\nlength_unit = "cm"\n' + joint * 32).n == 32


@pytest.mark.parametrize("field, value", [("a", "1e308"), ("d", "-1e7"), ("theta", "1e300"), ("max_accel", "1e308")])
def test_a_huge_number_in_an_arm_is_refused_with_its_field(field, value):
    fields = {"theta": "0", "d": "0", "a": "1", "alpha": "0", field: value}
    text = 'name = "x"\nlength_unit = "cm"\n[[joints]]\n' + "".join(f"{k} = {v}\n" for k, v in fields.items())
    with pytest.raises(ArmModelError, match=f"joint 1: field '{field}' must be at most 1e\\+06 in size"):
        parse_arm(text)


def test_a_bare_name_is_the_shipped_arm_even_beside_a_file_of_that_name(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    fake = 'name = "fake"\nlength_unit = "cm"\n[[joints]]\ntheta = 0\nd = 0\na = 1\nalpha = 0\n'
    Path("two_link_planar").write_text(fake)
    Path("two_link_planar.toml").write_text(fake)
    assert load_arm("two_link_planar").name == "two_link_planar"
    assert load_arm("two_link_planar.toml").name == "two_link_planar"
    assert load_arm("./two_link_planar").name == "fake"
    assert load_arm("./two_link_planar.toml").name == "fake"
    Path("mine").write_text(fake)
    with pytest.raises(ArmModelError, match="there is no arm called 'mine'") as err:
        load_arm("mine")
    assert err.value.hint == "a bare name is a shipped arm; to load the file 'mine' write './mine'"


def test_the_dh_editor_saves_by_the_write_rule(work):
    from types import SimpleNamespace

    from jointlang_kernel.robot.robot import Robot
    from jointlang_kernel.viewer import dh_editor

    victim = work.parent / "outside" / "victim.toml"
    victim.write_text("theirs")
    (work / "linked.toml").symlink_to(victim)
    editor = dh_editor(SimpleNamespace(robot=Robot("two_link_planar"), workdir=work)).editor
    editor.file_name.value = "linked.toml"
    assert editor.save() is None
    assert "does not write through symbolic links" in editor.status.value and victim.read_text() == "theirs"
    editor.file_name.value = "mine.toml"
    assert editor.save() == work.resolve() / "mine.toml"
    assert load_arm(str(work / "mine.toml")).n == 2 and "<code>%arm mine.toml</code>" in editor.status.value
    editor.file_name.value = "pen_arm.toml"          # a shipped arm's name: only a path loads the file
    editor.save()
    assert "<code>%arm ./pen_arm.toml</code>" in editor.status.value
