"""`jointlang run` of a program that neither plots nor exports stays lean: matplotlib, scipy (vision)
and the viewer are imported only by the runs that need them (graders run hundreds of plain programs)."""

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
print(json.dumps({"status": status, "heavy": heavy[:5]}), file=sys.stderr)
"""


def _run(tmp_path, source: str, *flags: str) -> dict:
    program = tmp_path / "prog.jc"
    program.write_text(source)
    env = dict(os.environ, PYTHONPATH=str(REPO))
    done = subprocess.run([sys.executable, "-c", PROBE, str(program), *flags], capture_output=True, text=True,
                          env=env, cwd=tmp_path, timeout=120)
    return {"stdout": done.stdout, **json.loads(done.stderr.strip().splitlines()[-1])}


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
