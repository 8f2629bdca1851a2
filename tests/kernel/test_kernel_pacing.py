"""One place decides robot.pace: the %speed factor, JOINTLANG_SPEED and whether a live view is shown."""

import pytest

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.pacing import Pacing, parse_speed
from jointlang_kernel.robot.robot import Robot


@pytest.mark.parametrize("raw, forced_max, factor", [
    ("max", True, 1.0), ("2.5", False, 2.5), ("", False, 1.0), ("fast", False, 1.0), (" MAX ", True, 1.0),
])
def test_jointlang_speed_sets_the_initial_pacing(raw, forced_max, factor):
    pacing = Pacing({"JOINTLANG_SPEED": raw})
    assert (pacing.forced_max, pacing.factor) == (forced_max, factor)


def test_runs_are_paced_only_while_a_live_view_is_shown():
    robot = Robot("two_link_planar")
    pacing = Pacing({})
    pacing.set_factor(4.0, robot)
    assert robot.pace is None
    pacing.view_shown(robot)
    assert robot.pace == 0.25
    pacing.set_factor(None, robot)
    assert robot.pace is None and pacing.label == "max"


def test_the_environment_forcing_max_wins_over_a_live_view_and_a_factor():
    robot = Robot("two_link_planar")
    pacing = Pacing({"JOINTLANG_SPEED": "max"}, live_view=True)
    pacing.set_factor(2.0, robot)
    assert robot.pace is None and pacing.label == "2x"


@pytest.mark.parametrize("text", ["0", "-1", "inf", "nan", "fast", ""])
def test_a_speed_that_is_not_a_positive_number_is_refused_with_the_usage(text):
    with pytest.raises(JointLangError) as caught:
        parse_speed(text)
    assert caught.value.hint.startswith("usage: %speed FACTOR|max")
    assert "from 0.01 to 1000" in caught.value.message
