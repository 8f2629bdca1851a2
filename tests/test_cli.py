"""`jointlang run` / `jointlang check`: output, the error format on stderr, exit statuses."""

from pathlib import Path

import pytest
from commands import jointlang

import jointlang_kernel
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


def test_version_prints_the_package_version(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out == f"jointlang {jointlang_kernel.__version__}\n"


def test_bad_flag_is_a_usage_error(capsys):
    with pytest.raises(SystemExit) as info:
        cli.main(["run", "--no-such-flag", "x.jc"])
    assert info.value.code == 2


def test_console_script_entry_point_runs_as_a_process(tmp_path):
    prog = tmp_path / "hello.jc"
    prog.write_text('void main() { printf("hello %d\\n", 42); }')
    proc = jointlang("run", str(prog), cwd=ROOT)
    assert (proc.returncode, proc.stdout, proc.stderr) == (0, "hello 42\n", "")


IMSHOW_PROGRAM = """void main() {
    ImShow(zeros(8, 8));            // black
    ImShow(255 * ones(8, 8));       // white
    PushJointPoly(1, [10], 1.0);
    StartTimer();
}
"""


def _centre_gray(png: Path) -> float:
    from matplotlib.image import imread

    pixels = imread(png)
    h, w = pixels.shape[:2]
    return float(pixels[h // 2, w // 2, :3].mean())


def test_plot_writes_the_imshow_images_beside_the_joint_plots(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("look.jc").write_text(IMSHOW_PROGRAM)
    assert cli.main(["run", "look.jc", "--plot", "out.png"]) == 0
    err = capsys.readouterr().err
    assert err.splitlines() == ["jointlang: wrote out-image1.png", "jointlang: wrote out-image2.png",
                                "jointlang: wrote out.png"]
    assert sorted(p.name for p in tmp_path.glob("*.png")) == ["out-image1.png", "out-image2.png", "out.png"]
    assert _centre_gray(tmp_path / "out-image1.png") == 0.0      # the first ImShow() is image 1
    assert _centre_gray(tmp_path / "out-image2.png") == 1.0


def test_plot_in_a_folder_keeps_the_images_in_that_folder(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("figs").mkdir()
    Path("look.jc").write_text('ImShow([0 255; 255 0]);\n')
    assert cli.main(["run", "look.jc", "--plot", "figs/run"]) == 0
    captured = capsys.readouterr().err
    assert captured.splitlines()[0] == "jointlang: wrote figs/run-image1.png"
    assert (tmp_path / "figs" / "run-image1.png").read_bytes()[:4] == b"\x89PNG"
    assert "no run to plot" in captured        # the joint plots need a run; the image was still written


def test_without_plot_imshow_says_once_how_to_get_the_images(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("look.jc").write_text(IMSHOW_PROGRAM)
    assert cli.main(["run", "look.jc"]) == 0
    assert capsys.readouterr().err == ("jointlang: ImShow() showed 2 images; add --plot OUT.png to write them "
                                       "as OUT-image1.png, OUT-image2.png\n")
    assert list(tmp_path.glob("*.png")) == []
    Path("one.jc").write_text("ImShow(zeros(2, 2));\nint x = 1 / 0;\n")
    assert cli.main(["run", "one.jc"]) == 1     # said even when the program then fails
    assert capsys.readouterr().err.splitlines()[0] == (
        "jointlang: ImShow() showed 1 image; add --plot OUT.png to write it as OUT-image1.png")


def test_a_plot_path_that_cannot_be_written_is_an_error_not_a_traceback(tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    Path("look.jc").write_text(IMSHOW_PROGRAM)
    assert cli.main(["run", "look.jc", "--plot", "missing/out.png"]) == 1
    err = capsys.readouterr().err
    assert "jointlang: error: cannot write missing/out-image1.png: No such file or directory" in err
    assert "jointlang: error: cannot write missing/out.png" in err and "Traceback" not in err


def test_help_says_where_the_images_go(capsys):
    with pytest.raises(SystemExit):
        cli.main(["run", "--help"])
    assert "OUT-image1.png" in " ".join(capsys.readouterr().out.split())
