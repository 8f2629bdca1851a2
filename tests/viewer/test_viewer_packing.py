"""The view's commands are packed by msgpack's C extension into exactly the bytes meshcat's own
packer (u-msgpack-python) writes: every command of a live view and of a stored replay, for every
shipped arm, with a trace, things on the table and one held in the hand, packed both ways."""

from __future__ import annotations

import math

import pytest
import umsgpack

from jointlang_kernel.robot.models import available_arms
from jointlang_kernel.session import Session
from jointlang_kernel.viewer import HeadlessView, export, packing, window
from jointlang_kernel.viewer.export import replay_payload


@pytest.fixture
def packed_both_ways(monkeypatch):
    """Every command packed from now on, checked against umsgpack's bytes; their types counted."""
    kinds: dict[str, int] = {}

    def both(lowered):
        fast = packing.pack(lowered)
        assert fast == umsgpack.packb(lowered)
        kind = lowered.get("type", "?")
        kinds[kind] = kinds.get(kind, 0) + 1
        return fast

    monkeypatch.setattr(window, "pack", both)
    monkeypatch.setattr(export, "pack", both)
    return kinds


@pytest.mark.parametrize("arm", available_arms())
def test_a_live_view_and_its_replay_pack_as_meshcat_packs(arm, packed_both_ways):
    s = Session(arm, warn=lambda text: None)
    view = HeadlessView(s.robot)
    s.robot.observers.append(view)
    moves = "".join(f"PushJointPoly({j}, [0; 0.06; -0.02], 3); " for j in range(1, s.robot.arm.n + 1))
    s.execute(f"Trace(1); {moves}StartTimer(); Wait(3);")
    replay_payload(s.robot.arm, s.robot.recording, workspace=s.robot.workspace)
    assert {"set_object", "set_transform", "set_animation"} <= set(packed_both_ways)


def test_things_and_a_held_object_pack_as_meshcat_packs(packed_both_ways):
    s = Session("scara_gripper", warn=lambda text: None)
    view = HeadlessView(s.robot)
    s.robot.observers.append(view)
    s.execute('int b = PlaceBox(45, 0, 4, 4, 4, 0, "red"); int c = PlaceCylinder(-20, 20, 3, 5, "green");'
              "int o = PlaceObstacle(0, -30, 10, 5, 8, 0); SetJointAngle(3, 21); Grip(1); SetJointAngle(3, 11);"
              "PushJointPoly(1, [0; 67.5; -33.75], 2); StartTimer(); Wait(2);")
    replay_payload(s.robot.arm, s.robot.recording, workspace=s.robot.workspace)
    assert packed_both_ways["set_object"] >= 4 and packed_both_ways["set_animation"] == 1


@pytest.mark.parametrize("value", [0, 1, -1, 127, 128, 255, 256, -32, -33, 65535, 65536, 2**32, -(2**31) - 1,
                                   2**63, 0.5, -0.0, math.inf, 1e300, True, False, None, "", "é" * 40,
                                   "x" * 300, b"", b"\x00" * 70000, [], [1] * 20, {"k": [1.5, "v"]},
                                   umsgpack.Ext(0x17, b"\x00" * 64)])
def test_each_kind_of_value_packs_as_meshcat_packs(value):
    assert packing.pack({"value": value}) == umsgpack.packb({"value": value})


def test_what_meshcat_cannot_pack_is_refused():
    with pytest.raises(TypeError):
        packing.pack({"value": object()})
