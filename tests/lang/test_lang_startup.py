"""`jointlang run` of a program that neither plots nor exports stays lean: matplotlib, scipy (vision)
and the viewer are imported only by the runs that need them, numpy only by a program that uses a
matrix or the arm (graders run hundreds of plain programs)."""

import json
import os
import subprocess
import sys
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]

PROBE = """
import json, sys
from jointlang_kernel import cli
status = cli.main(["run", sys.argv[1], *sys.argv[2:]])
heavy = sorted(m for m in sys.modules
               if m.split(".")[0] in ("matplotlib", "scipy") or m.startswith("jointlang_kernel.viewer"))
print(json.dumps({"status": status, "heavy": heavy[:5], "numpy": "numpy" in sys.modules}), file=sys.stderr)
"""


def _run(tmp_path, source: str, *flags: str) -> dict:
    program = tmp_path / "prog.jc"
    program.write_text(source)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    done = subprocess.run([sys.executable, "-c", PROBE, str(program), *flags], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=120)
    *said, probe = done.stderr.strip().splitlines()
    return {"stdout": done.stdout, "stderr": "\n".join(said), **json.loads(probe)}


def test_a_plain_program_imports_neither_matplotlib_scipy_nor_the_viewer(tmp_path):
    result = _run(tmp_path, 'double x = sind(30);\nprintf("%.2f\\n", x);\n')
    assert result["status"] == 0
    assert result["stdout"] == "0.50\n"
    assert result["heavy"] == []


def test_a_robot_run_without_plots_stays_lean(tmp_path):
    source = "PushJointPoly(1, [0.5], 1.0);\nStartTimer();\nWait(1.5);\nprintf(\"done\\n\");\n"
    result = _run(tmp_path, source)
    assert result["status"] == 0, result
    assert result["stdout"] == "done\n"
    assert result["heavy"] == []


def test_asking_for_a_plot_does_import_matplotlib(tmp_path):
    """The probe itself can see matplotlib arrive, so the lean runs above are not a blind spot."""
    source = "PushJointPoly(1, [0.5], 1.0);\nStartTimer();\nWait(1.5);\n"
    result = _run(tmp_path, source, "--plot", "joints.png")   # inside the working folder, by the write rule
    assert result["status"] == 0, result
    assert "matplotlib" in result["heavy"]
    assert (tmp_path / "joints.png").stat().st_size > 0


FIB = """int fib(int n) {
    if (n < 2)
        return n;
    return fib(n - 1) + fib(n - 2);
}

void main() {
    double s = 0;
    for (int i = 0; i < 1000; i++) {
        s = s + i * 0.5 - s / 1000.0;
    }
    printf("%d %.3f %s %g\\n", fib(15), s, "ok", sqrt(2.0) * 1e308 * 10);
}
"""


def test_a_scalar_program_runs_without_importing_numpy(tmp_path):
    result = _run(tmp_path, FIB)
    assert result["status"] == 0, result
    s = 0.0
    for i in range(1000):   # the same loop in CPython
        s = s + i * 0.5 - s / 1000.0
    assert result["stdout"] == f"610 {s:.3f} ok inf\n"      # fib(15) = 610; the overflow is Inf, as in C
    assert result["numpy"] is False


def test_a_program_using_the_arm_imports_numpy_for_it(tmp_path):
    """The probe sees numpy arrive, so the scalar run above is not a blind spot."""
    result = _run(tmp_path, 'SetJointAngle(1, 30);\nprintf("%g\\n", GetJointAngle(1));\n')
    assert result["status"] == 0, result
    assert result["stdout"] == "30\n"
    assert result["numpy"] is True


def test_numpy_imported_by_a_running_program_overflows_to_inf_without_a_warning(tmp_path):
    """The program's first matrix (a local: a global one is made before the run) imports numpy mid-run;
    its overflow is still Inf and its Inf - Inf NaN, silently, as in C."""
    result = _run(tmp_path, 'void main() {\n    int n = 2;\n    matrix A = [1e308 -1e308] * n;\n'
                            '    disp(A);\n    disp(A - A);\n}\n')
    assert result["status"] == 0, result
    assert result["numpy"] is True
    assert result["stdout"].split() == ["Inf", "-Inf", "NaN", "NaN"]
    assert result["stderr"] == ""
