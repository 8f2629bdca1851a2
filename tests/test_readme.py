"""The README's first program is real: it runs and moves the arm where it says."""

import re
from pathlib import Path

from jointlang_kernel.session import Session

README = Path(__file__).resolve().parents[1] / "README.md"


def test_readme_first_program_moves_joint_1_to_90_degrees(capsys):
    program = re.search(r"## A first program\s+```c\n(.*?)```", README.read_text(), re.S).group(1)
    shown = []
    session = Session("two_link_planar", display=shown.append)
    session.execute(program, "first.jc")
    out = capsys.readouterr().out
    assert re.fullmatch(r"theta1 = 89\.\d\d deg at t = 3\.0 s\n", out)
    assert abs(session.robot.q[0] - 90) < 0.2
    assert shown, "Plot() showed no figure"
