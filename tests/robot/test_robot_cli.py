"""`jointlang run` with the robot options."""

from pathlib import Path

import pytest
from commands import jointlang

from jointlang_kernel.cli import main

EXAMPLES = Path(__file__).resolve().parents[2] / "examples"


@pytest.mark.parametrize("name", ["assignment1", "assignment2"])
def test_assignments_write_plots_trace_and_m_file(tmp_path, monkeypatch, capsys, name):
    monkeypatch.chdir(tmp_path)
    code = main(["run", str(EXAMPLES / f"{name}.jc"), "--arm", "two_link_planar",
                 "--plot", "joints.png", "--export-m", "run.m", "--trace", "trace.png"])
    assert code == 0, capsys.readouterr().err
    for png in ("joints.png", "trace.png"):
        assert (tmp_path / png).read_bytes()[:4] == b"\x89PNG"
    assert "pos = [" in (tmp_path / "run.m").read_text()


def test_arm_option_takes_a_path(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    arm = tmp_path / "mine.toml"
    arm.write_text('name = "mine"\nlength_unit = "cm"\n[[joints]]\ntheta = 0\nd = 0\na = 5\nalpha = 0\n')
    prog = tmp_path / "p.jc"
    prog.write_text('void main() { printf("%d\\n", NumJoints()); }')
    assert main(["run", str(prog), "--arm", str(arm)]) == 0
    assert capsys.readouterr().out == "1\n"


def test_bad_arm_name_is_an_error_not_a_traceback(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    prog = tmp_path / "p.jc"
    prog.write_text("void main() { }")
    assert main(["run", str(prog), "--arm", "robocop"]) == 1
    err = capsys.readouterr().err
    assert "there is no arm called 'robocop'" in err and "Traceback" not in err


def test_limit_trip_prints_the_message_exits_1_and_still_writes_outputs(tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    prog = tmp_path / "trip.jc"
    prog.write_text("void main() {\n    PushJointPoly(2, [100], 5.0);\n    StartTimer();\n}\n")
    code = main(["run", str(prog), "--plot", "p.png", "--export-m", "trip.m"])
    err = capsys.readouterr().err
    assert code == 1
    # from 180 deg, clamped at 180 deg/s^2: p = 180.9, 183.6, 188.1, 194.4 at t = 0.1 .. 0.4
    assert "joint 2 (elbow) tripped its upper limit switch (190 deg) at t = 0.4 s, at 194.4 deg" in err
    assert (tmp_path / "p.png").exists()
    text = (tmp_path / "trip.m").read_text()
    last = text.split("pos = [\n", 1)[1].split("\n];", 1)[0].splitlines()[-1]
    assert float(last.split()[1]) == pytest.approx(194.4)


def test_check_knows_the_robot_builtins(tmp_path, capsys):
    assert main(["check", str(EXAMPLES / "assignment2.jc")]) == 0


def _jointlang(tmp_path, source):
    prog = tmp_path / "prog.jc"
    prog.write_text(source)
    return jointlang("run", "prog.jc", cwd=tmp_path)


def test_the_cli_notes_held_back_joints_and_short_pushes_on_stderr(tmp_path):
    proc = _jointlang(tmp_path, "void main() {\n    PushJointPoly(1, [90], 1);\n    PushJointPoly(2, [-5], 0.1);\n"
                                "    StartTimer();\n    printf(\"done\\n\");\n}\n")
    assert proc.returncode == 0 and proc.stdout == "done\n"
    assert proc.stderr.splitlines() == [
        "warning: prog.jc:3:5: the polynomial for joint 2 lasts 0.1 s, no more than one tick (dt = 0.1 s): the "
        "simulator asks for its velocity at one tick at most, or at none when it falls between two ticks; "
        "give a polynomial several ticks",
        "warning: joint 1 (shoulder) was held back by its 180°/s² limit for 0.8 s and ended 0.0° from where its "
        "polynomials lead (90.0°)",
    ]


def test_a_cli_program_stopped_before_start_timer_prints_only_its_error(tmp_path):
    """Issue 12: no 'StartTimer() was never called' warning ahead of the real error."""
    proc = _jointlang(tmp_path, "void main() {\n    PushJointPoly(1, [10], 1);\n    int x = 1 / 0;\n    StartTimer();\n}\n")
    assert proc.returncode == 1
    assert proc.stderr.startswith("prog.jc:3:13: error: integer division by zero") and "warning" not in proc.stderr
