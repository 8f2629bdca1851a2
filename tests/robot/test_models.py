"""Arm model files: the shipped arms, the defaults, and errors naming file, joint and field."""

import pytest

from jointlang_kernel.errors import ArmModelError
from jointlang_kernel.robot.models import arm_to_toml, available_arms, load_arm, parse_arm

SHIPPED = {"two_link_planar", "pen_arm", "three_link_planar", "scara", "stanford", "puma560", "ur5"}

MINIMAL = """
name = "m"
length_unit = "cm"
[[joints]]
theta = 0
d = 0
a = 1
alpha = 0
"""


def test_every_required_arm_is_shipped_and_loads():
    assert SHIPPED <= set(available_arms())
    for name in available_arms():
        arm = load_arm(name)
        assert arm.name == name
        assert arm.dt == 0.1


def test_shipped_arm_files_cite_their_dh_source():
    from jointlang_kernel.resources import arms_dir

    for name in available_arms():
        text = (arms_dir() / f"{name}.toml").read_text()
        assert text.startswith("#"), name
        assert any(w in text.lower() for w in ("source", "values", "table")), name


def test_two_link_arm_is_the_papers_and_can_start_folded():
    arm = load_arm("two_link_planar")
    assert [j.a for j in arm.joints] == [35.0, 35.0]
    lo, hi = arm.joints[1].range
    assert lo <= 180.0 <= hi and arm.joints[0].range[0] <= 0.0
    assert arm.home().tolist() == [0.0, 180.0]


def test_pen_arm_has_a_paper():
    assert load_arm("pen_arm").paper is not None


def test_four_dh_numbers_are_enough_and_defaults_apply():
    arm = parse_arm(MINIMAL)
    j = arm.joints[0]
    assert (j.type, j.name, j.range, j.max_accel, j.home) == ("revolute", "joint1", (-180.0, 180.0), 180.0, 0.0)
    prismatic = parse_arm(MINIMAL.replace("theta = 0", 'type = "prismatic"\ntheta = 0')).joints[0]
    assert (prismatic.range, prismatic.max_accel, prismatic.home) == ((0.0, 100.0), 100.0, 0.0)


@pytest.mark.parametrize(
    "edit, words",
    [
        (lambda s: s.replace("a = 1\n", ""), ["joint 1", "'a'", "missing"]),
        (lambda s: s.replace("a = 1", 'a = "long"'), ["joint 1", "'a'", "number"]),
        (lambda s: s + "range = [10, 5]\n", ["joint 1", "'range'", "min > max"]),
        (lambda s: s + "colour = 3\n", ["joint 1", "unknown field 'colour'"]),
        (lambda s: "speed = 2\n" + s, ["unknown key 'speed'"]),
        (lambda s: s.replace('length_unit = "cm"\n', ""), ["'length_unit'", "missing"]),
        (lambda s: s + "home = 500\n", ["joint 1", "'home'", "outside the range"]),
        (lambda s: s + "max_accel = -1\n", ["joint 1", "'max_accel'", "positive"]),
        (lambda s: s.replace("theta = 0", 'type = "spherical"\ntheta = 0'), ["joint 1", "'type'"]),
    ],
)
def test_a_bad_file_names_the_file_the_joint_and_the_field(tmp_path, edit, words):
    path = tmp_path / "bad_arm.toml"
    path.write_text(edit(MINIMAL))
    with pytest.raises(ArmModelError) as info:
        load_arm(path)
    text = info.value.render()
    assert "bad_arm.toml" in text
    for w in words:
        assert w in text


def test_a_second_joint_is_named_by_number_and_name(tmp_path):
    path = tmp_path / "two.toml"
    path.write_text(MINIMAL + '\n[[joints]]\nname = "elbow"\ntheta = 0\nd = 0\nalpha = 0\n')
    with pytest.raises(ArmModelError, match=r"joint 2 \('elbow'\): missing field 'a'"):
        load_arm(path)


def test_toml_syntax_errors_are_arm_model_errors(tmp_path):
    path = tmp_path / "broken.toml"
    path.write_text("name = \n")
    with pytest.raises(ArmModelError, match="not valid TOML"):
        load_arm(path)


def test_unknown_arm_name_lists_the_shipped_arms():
    with pytest.raises(ArmModelError) as info:
        load_arm("no_such_arm")
    assert "two_link_planar" in info.value.hint


def test_paper_u_must_lie_in_the_plane():
    text = MINIMAL + "[paper]\norigin=[0,0,0]\nnormal=[0,0,1]\nu=[0,1,1]\nextent=[1,1]\ntolerance=0.1\n"
    with pytest.raises(ArmModelError, match="perpendicular"):
        parse_arm(text)


@pytest.mark.parametrize("name", sorted(SHIPPED))
def test_arm_to_toml_reads_back_to_the_same_arm(name):
    arm = load_arm(name)
    again = parse_arm(arm_to_toml(arm), filename=arm.source)
    assert again == arm
