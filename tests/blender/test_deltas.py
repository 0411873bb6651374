"""A switch to quaternion rotation keeps what an object plays where it has a delta rotation: Blender
turns it by delta_rotation_euler in an Euler mode and by delta_rotation_quaternion in quaternion mode
(matrix_basis: delta times rotation), so the switch carries the delta over; an animated delta refuses
the switch for that object alone. Checked against matrix_basis every 1/16 frame."""
import math

import bpy
import numpy as np
import pytest
from mathutils import Euler, Quaternion

import channels
import scenes
from rotblend_addon.blender import bake, switch, targets
from rotblend_addon.core.checks import Refusal
from rotblend_addon.core.options import BakeOptions

d = math.radians
FRAMES = np.arange(-4.0, 45.01, 1 / 16)
MULTI = [(1, (0.0, 0.0, 0.0)), (10, (d(70), d(40), d(-20))), (20, (d(10), d(110), d(60))),
         (30, (d(-50), d(30), d(150))), (40, (d(20), d(-40), d(90)))]


def run(obs, **options):
    native = __import__("rotblend_addon").native.load()
    return bake.bake(native, [targets.Target(o) for o in obs], BakeOptions(**options))


def worst_deg(a, b):
    return max(math.degrees(scenes.angle(x, y)) for x, y in zip(a, b))


@pytest.mark.parametrize("mode", ["XYZ", "ZXY"])
def test_a_static_delta_is_carried_over_to_quaternion_rotation(mode):
    ob = scenes.keyed("delta", mode, MULTI)
    ob.delta_rotation_euler = (d(30), d(-15), d(45))
    ob.delta_rotation_quaternion = Quaternion((0, 1, 0), 1.0)  # set, unused in an Euler mode
    plain = scenes.keyed("plain", mode, MULTI)  # the same keys and no delta: its bake is the rebake alone
    before = scenes.playback([ob, plain], FRAMES)
    r = run([ob, plain], output_mode="QUATERNION")
    after = scenes.playback([ob, plain], FRAMES)
    assert ob.rotation_mode == "QUATERNION" and ob[switch.ORIGINAL_MODE] == mode
    assert tuple(ob[switch.ORIGINAL_DELTA]) == pytest.approx(tuple(Quaternion((0, 1, 0), 1.0)))
    delta = Euler((d(30), d(-15), d(45)), mode).to_quaternion()
    # what it plays is the delta after the rebake: as the object without a delta plays, turned by it
    assert worst_deg(after[0], [delta @ Quaternion(q) for q in after[1]]) < 1e-4
    at_keys = np.isin(FRAMES, [f for f, _ in MULTI])
    assert worst_deg(before[0][at_keys], after[0][at_keys]) < 1e-4  # every key pose as it was
    t = {x["target"]: x for x in r["targets"]}
    assert t["delta"]["delta_carried_over"] and "delta_carried_over" not in t["plain"]
    # the visible change is the rebake's, as the report says
    assert worst_deg(before[0], after[0]) == pytest.approx(t["delta"]["compare"]["max_deviation_deg"], abs=0.05)
    assert any("its delta rotation is now delta_rotation_quaternion's" in n for n in r["notes"])
    ob.rotation_mode = ob[switch.ORIGINAL_MODE]  # back: the original action plays as it did, delta and all
    channels.assign(ob, bpy.data.actions["deltaAction"])
    assert worst_deg(before[0], scenes.playback([ob], FRAMES)[0]) < 1e-4


def test_an_animated_delta_refuses_the_switch_for_that_object_alone():
    ob = scenes.keyed("keyed delta", "XYZ", MULTI)
    for f, z in ((1, 0.0), (40, d(90))):
        ob.delta_rotation_euler = (0, 0, z)
        ob.keyframe_insert("delta_rotation_euler", index=2, frame=f)
    other = scenes.keyed("other", "XYZ", MULTI)
    keys = scenes.snapshot(ob.animation_data.action)
    r = run([ob, other], output_mode="QUATERNION")
    assert [x["target"] for x in r["refused"]] == ["keyed delta"]
    assert r["refused"][0]["why"].startswith("keyed delta: delta_rotation_euler[2] is animated")
    assert ob.rotation_mode == "XYZ" and scenes.snapshot(ob.animation_data.action) == keys
    assert other.rotation_mode == "QUATERNION"
    with pytest.raises(Refusal, match=r"delta_rotation_euler\[2\] is animated"):
        run([ob], output_mode="QUATERNION")
    assert run([ob])["targets"][0]["written_channels"] == 3  # keeping the rotation mode, it bakes
