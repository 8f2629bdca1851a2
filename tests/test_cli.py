"""`jointlang run` / `jointlang check`: output, the error format on stderr, exit statuses."""

import subprocess
import sys
from pathlib import Path

import pytest

from jointlang_kernel import cli

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


def test_run_example1_solves_the_system(capsys):
    assert cli.main(["run", str(EXAMPLES / "example1_linear_system.jc")]) == 0
    assert capsys.readouterr().out == "x = 0.830508\ny = -0.932203\nz = 0.779661\n"


def test_run_example2_prints_the_factorial(capsys):
    assert cli.main(["run", str(EXAMPLES / "example2_factorial.jc")]) == 0
    assert capsys.readouterr().out == "The factorial of 5.000000 is 120.000000\n"


def test_program_error_goes_to_stderr_with_location_and_exit_1(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("prog.jc").write_text('printf("start\\n");\nint x = 1 / 0;\n')
    assert cli.main(["run", "prog.jc"]) == 1
    captured = capsys.readouterr()
    assert captured.out == "start\n"
    assert captured.err.splitlines() == [
        "prog.jc:2:9: error: integer division by zero",
        "    2 | int x = 1 / 0;",
        "      |         ^^^^^",
    ]


def test_check_compiles_only(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("ok.jc").write_text('printf("ran\\n");')
    Path("bad.jc").write_text("int x = 1\n")
    assert cli.main(["check", "ok.jc"]) == 0
    assert capsys.readouterr().out == ""
    assert cli.main(["check", "bad.jc"]) == 1
    assert capsys.readouterr().err.startswith("bad.jc:1:10: error: missing ';'")


def test_unknown_file_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", "no_such_program.jc"])
    assert info.value.code == 2
    assert "no such file: no_such_program.jc" in capsys.readouterr().err


def test_bad_flag_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", "--no-such-flag", "x.jc"])
    assert info.value.code == 2


def test_console_script_entry_point_runs_as_a_process(tmp_path):
    prog = tmp_path / "hello.jc"
    prog.write_text('void main() { printf("hello %d\\n", 42); }')
    proc = subprocess.run([sys.executable, "-m", "jointlang_kernel.cli", "run", str(prog)],
                          capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "hello 42\n", "")
