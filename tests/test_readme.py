"""The README's first steps are real: the first program moves the hand and draws a trace, and
the set-up commands make their own virtual environment, the test command being CI's."""

import re
from pathlib import Path

import numpy as np

from jointlang_kernel.session import Session

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def _section(title: str) -> str:
    return re.search(rf"## {re.escape(title)}\n(.*?)\n## ", README, re.S).group(1)


def _commands() -> list[str]:
    """The two commands of "Set up", without their comment lines."""
    blocks = re.findall(r"```sh\n(.*?)```", _section("Set up"), re.S)
    return [" ".join(line for line in block.splitlines() if not line.startswith("#")).strip() for block in blocks]


def test_readme_first_program_moves_the_hand_and_draws_its_path(capsys):
    program = re.search(r"```c\n(.*?)```", _section("A first program"), re.S).group(1)
    shown = []
    session = Session("two_link_planar", display=shown.append)
    start = session.robot.hand().copy()
    session.execute(program, "first.jc")
    out = capsys.readouterr().out
    assert out == "joints at 89.9 and 90.1 deg, hand at (-34.9, 35.0) cm, t = 3.0 s\n"
    assert out.strip() in _section("A first program")  # the README quotes what it prints
    rec = session.robot.recording
    moved = np.linalg.norm(session.robot.hand() - start)
    assert moved > 45.0  # from the base to (-35, 35) cm: about 49.5 cm
    dots = rec.hand[rec.traced]
    assert len(dots) == len(rec) > 20
    assert np.ptp(dots[:, 0]) > 30.0 and np.ptp(dots[:, 1]) > 30.0  # the dots spread over the path
    assert shown, "Plot() showed no figure"


def test_both_set_up_commands_make_and_activate_a_virtual_environment():
    lab, tests = _commands()
    venv = "python3 -m venv .venv && . .venv/bin/activate && "
    assert lab == venv + 'pip install ".[lab]" && jupyter lab notebooks/'
    assert tests.endswith(venv + 'pip install ".[test]" && python -m pytest --all')  # every test, as CI
    assert "python3-venv" in tests.split(" && ")[1]  # Debian's venv module is a package of its own
    assert "apt-get install python3-venv" in _section("Set up")


def test_ci_runs_every_step_of_the_readme_test_command_in_order():
    ci = (ROOT / ".ci" / "run").read_text()
    _lab, tests = _commands()
    at = 0
    for step in tests.split(" && "):
        found = ci.find(step, at)
        assert found >= 0, f".ci/run lacks the README's step {step!r} (after position {at})"
        at = found + len(step)
