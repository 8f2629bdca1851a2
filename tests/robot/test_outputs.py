"""Plots and the MATLAB/Octave export of a recording."""

import struct
import subprocess

import numpy as np
import pytest
from matplotlib.figure import Figure
from tools import needed

from jointlang_kernel.errors import JointLangRuntimeError
from jointlang_kernel.robot import plots
from jointlang_kernel.robot.mfile import m_number, m_script, resolve_export_path, write_m
from jointlang_kernel.robot.robot import Robot


@pytest.fixture
def recording():
    robot = Robot("two_link_planar")
    robot.set_trace(True)
    robot.push(1, [0.0, 60.0, -20.0], 3.0)
    robot.push(2, [0.0, -120.0, 40.0], 3.0)
    robot.start()
    robot.finish()
    return robot.recording


def test_joint_figure_draws_position_red_velocity_blue_acceleration_green_and_the_commanded_dashed(recording):
    fig = plots.joint_figure(recording, 1)
    assert isinstance(fig, Figure)
    ax = fig.axes[0]
    lines = ax.get_lines()
    assert [(ln.get_color(), ln.get_linestyle()) for ln in lines] == [
        ("red", "-"), ("blue", "-"), ("green", "-"), ("red", "--"), ("blue", "--")]
    np.testing.assert_array_equal(lines[0].get_ydata(), recording.pos[:, 1])
    np.testing.assert_array_equal(lines[3].get_ydata(), recording.cmd_pos[:, 1])
    np.testing.assert_array_equal(lines[4].get_ydata(), recording.cmd_vel[:, 1])
    legend = [text.get_text() for text in ax.get_legend().get_texts()]
    assert legend[3:] == ["commanded position", "commanded velocity"]
    assert "Joint 2 (elbow)" in ax.get_title()
    assert ax.get_xlabel() == "time (s)" and "deg/s" in ax.get_ylabel()


def test_plot_makes_one_figure_per_joint_and_the_trace(recording):
    figs = plots.run_figures(recording)
    assert len(figs) == 3
    assert "trace" in figs[-1].axes[0].get_title().lower()


def test_trace_has_a_dot_at_every_traced_tick(recording):
    ax = plots.trace_figure(recording).axes[0]
    dots = [ln for ln in ax.get_lines() if ln.get_marker() == "." and ln.get_linestyle() == "None"]
    assert len(dots) == 1 and len(dots[0].get_xdata()) == len(recording) == 31


def test_pen_arm_trace_draws_ink_only_in_contact():
    robot = Robot("pen_arm")
    robot.set_pose([45, 90, 10.0])        # pen down on the sheet at (0, 49.5)
    robot.set_trace(True)
    robot.push(1, [-10.0], 1.0)          # sweep the shoulder: the tip slides along the sheet
    robot.start()
    robot.finish()
    rec = robot.recording
    ink = rec.ink
    assert ink[0] and ink.sum() > 5
    fig = plots.trace_figure(rec)
    assert any(ln.get_label() == "ink" for ln in fig.axes[0].get_lines())


def test_figures_render_to_png(tmp_path, recording):
    out = tmp_path / "joints.png"
    plots.joints_figure(recording).savefig(out)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_m_script_writes_every_number_exactly(recording):
    text = m_script(recording)
    assert "t = [" in text and "pos = [" in text and "hand = [" in text
    assert "cmd_pos = [" in text and "cmd_vel = [" in text
    line = text.split("pos = [\n", 1)[1].split("\n", 2)[1]  # second sample
    assert [float(x) for x in line.split()] == recording.pos[1].tolist()
    times = text.split("t = [\n", 1)[1].split("\n];", 1)[0].split("\n")
    assert times[:4] == ["0", "0.1", "0.2", "0.3"] and times[-1] == "3"


@pytest.mark.parametrize("value, text", [
    (0.1, "0.1"), (0.30000000000000004, "0.30000000000000004"), (3.0, "3"), (-0.0, "-0"), (1e-05, "1e-05"),
    (1.5e300, "1.5e+300"), (5e-324, "5e-324"), (2.0 ** 53, "9007199254740992"), (-12.25, "-12.25"),
    (float("inf"), "Inf"), (float("-inf"), "-Inf"), (float("nan"), "NaN"),
])
def test_m_numbers_are_the_shortest_text_that_reads_back(value, text):
    assert m_number(value) == text
    if value == value:
        assert float(text.replace("Inf", "inf")) == value


def test_export_is_atomic_and_leaves_no_temp_files(tmp_path, recording):
    target = tmp_path / "run.m"
    target.write_text("old")
    write_m(recording, "run.m", tmp_path)
    assert target.read_text().startswith("% JointLang recording")
    assert [p.name for p in tmp_path.iterdir()] == ["run.m"]


def test_export_into_a_missing_folder_outside_an_export_is_a_clear_error(tmp_path, recording):
    """A path not resolved inside a working directory (the CLI's --export-m) gets no folders made for it."""
    with pytest.raises(JointLangRuntimeError, match="cannot write"):
        write_m(recording, "nowhere/run.m", tmp_path, make_folders=False)


def test_an_export_path_inside_the_working_directory_gets_its_folders(tmp_path, recording):
    target = resolve_export_path("a/b/run.m", tmp_path)
    written = write_m(recording, target, workdir=tmp_path)
    assert written == tmp_path.resolve() / "a" / "b" / "run.m"
    assert written.read_text().startswith("% JointLang recording")


def test_export_paths_must_stay_under_the_working_directory(tmp_path):
    assert resolve_export_path("out/./run.m", tmp_path).as_posix() == "out/run.m"
    for bad in ("../run.m", "/tmp/run.m", "a/../../run.m", "a/../run.m", "~/run.m"):
        with pytest.raises(JointLangRuntimeError, match="inside the working directory"):
            resolve_export_path(bad, tmp_path)
    with pytest.raises(JointLangRuntimeError, match="end in .m"):
        resolve_export_path("run.txt", tmp_path)


def test_octave_reads_every_number_of_the_export_back_bit_for_bit(tmp_path, recording):
    needed("octave-cli")
    write_m(recording, "run.m", tmp_path)
    series = ["t", "pos", "vel", "acc", "cmd_pos", "cmd_vel", "hand"]
    script = (
        "source('run.m'); "
        "fid = fopen('check.txt', 'w'); "
        "fprintf(fid, '%d %d %d %d\\n', size(t, 1), size(pos, 2), size(cmd_vel, 1), size(hand, 2)); "
        f"all = [{'; '.join(f'{name}(:)' for name in series)}]; "
        "fprintf(fid, '%s\\n', cellstr(num2hex(all)){:}); fclose(fid);"
    )
    proc = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", script], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60, env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert proc.returncode == 0, proc.stderr
    lines = (tmp_path / "check.txt").read_text().split("\n")
    assert lines[0].split() == ["31", "2", "31", "3"]
    expected = np.concatenate([np.asarray(getattr(recording, name), dtype=float).ravel(order="F") for name in series])
    assert [x for x in lines[1:] if x] == [struct.pack(">d", x).hex() for x in expected.tolist()]


def test_the_plotting_code_of_the_export_runs_in_octave(tmp_path, recording):
    """Forced on (figures invisible), the plotting part makes one figure per joint plus the trace."""
    needed("octave-cli")
    needed("gnuplot")
    text = m_script(recording).replace("if jl_can_plot\n", "set(0, 'defaultfigurevisible', 'off');\nif true\n")
    (tmp_path / "forced.m").write_text(text)
    script = ("graphics_toolkit('gnuplot'); source('forced.m'); "
              "fid = fopen('n.txt', 'w'); fprintf(fid, '%d', numel(get(0, 'children'))); fclose(fid);")
    proc = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", script], cwd=tmp_path,
                          capture_output=True, text=True, timeout=60, env={"PATH": "/usr/bin:/bin", "HOME": str(tmp_path)})
    assert proc.returncode == 0, proc.stderr
    assert "plots skipped" not in proc.stdout
    assert (tmp_path / "n.txt").read_text() == "3"
