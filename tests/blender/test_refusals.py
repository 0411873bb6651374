"""Each refusal changes nothing and says what and where; one target refused never stops the others."""
import json
import math
import os
import re
import tempfile

import bpy
import pytest

import channels
import scenes
from rotblend_addon.blender import bake, compare, targets
from rotblend_addon.core import report as report_mod
from rotblend_addon.core.checks import Refusal
from rotblend_addon.core.options import BakeOptions, OptionError

FRAMES, QUATS = scenes.key_rotations()
d = math.radians


def state():
    """Everything a bake could change: every action's keys, assignments, modes, the action list."""
    return ({a.name: scenes.snapshot(a) for a in bpy.data.actions},
            {o.name: (o.animation_data.action.name if o.animation_data and o.animation_data.action else None,
                      o.rotation_mode, tuple(b.rotation_mode for b in o.pose.bones) if o.pose else ())
             for o in bpy.data.objects},
            sorted((a.name, a.use_fake_user) for a in bpy.data.actions))


def refuse(match, **props):
    """The selected target `bad` is refused with a message matching `match`: alone, the bake changes
    nothing and fails with it; beside a good one, `bad` is refused alone (listed in the report with
    why, left as it was) and the good one is baked."""
    bad = bpy.data.objects.get("bad")
    good = bpy.data.objects.get("good")
    if good is not None and good.select_get():
        action, keys = bad.animation_data.action, scenes.snapshot(bad.animation_data.action)
        assert bpy.ops.rotblend.bake(**props) == {"FINISHED"}
        report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
        assert [x["target"] for x in report["refused"]] == ["bad"] and re.search(match, report["refused"][0]["why"])
        assert any(re.search(match, n) for n in report["notes"])
        assert [t["target"] for t in report["targets"]] == ["good"] and report["targets"][0]["written_channels"] > 0
        assert good.animation_data.action.name.endswith(".rotblend")
        assert bad.animation_data.action == action and scenes.snapshot(action) == keys
        scenes.select_only(bad)
    before = state()
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.rotblend.bake(**props)
    assert state() == before


def rig():
    """A good object and a bad one, both selected: the bad one is refused alone (refuse)."""
    good = scenes.keyed_object("good", "XYZ", FRAMES, QUATS)
    bad = scenes.keyed_object("bad", "QUATERNION", FRAMES, QUATS)
    scenes.select_only(good, bad)
    return bad


def test_driver_on_a_rotation_channel():
    bad = rig()
    channels.of(bad).remove(channels.of(bad).find("rotation_quaternion", index=2))
    bad.driver_add("rotation_quaternion", 2)
    refuse(r"bad: rotation_quaternion\[2\] has a driver")


def test_fcurve_modifier_unless_asked():
    bad = rig()
    channels.of(bad).find("rotation_quaternion", index=1).modifiers.new("NOISE")
    refuse(r"bad: rotation_quaternion\[1\] has F-curve modifiers \(NOISE\).*Bake Modifiers")
    assert bpy.ops.rotblend.bake(bake_modifiers=True) == {"FINISHED"}


def test_a_cycles_modifier_on_some_channels_only():
    # a loop is baked when every rotation channel loops; one looping channel alone is no loop
    bad = rig()
    channels.of(bad).find("rotation_quaternion", index=1).modifiers.new("CYCLES")
    refuse(r"bad: only some of rotation_quaternion's channels have a Cycles modifier")
    refuse(r"bad: only some of rotation_quaternion's channels", bake_modifiers=True)


def test_a_mirroring_cycles_modifier():
    bad = rig()
    for i in range(4):
        channels.of(bad).find("rotation_quaternion", index=i).modifiers.new("CYCLES").mode_after = "MIRROR"
    refuse(r"bad: rotation_quaternion\[0\] has a Cycles modifier that mirrors \(REPEAT, MIRROR\)")


def test_zero_quaternion_key():
    bad = rig()
    for i in range(4):
        fc = channels.of(bad).find("rotation_quaternion", index=i)
        fc.keyframe_points[2].co.y = 0.0
        fc.update()  # as an edit in the Graph Editor leaves it
    refuse(r"bad: rotation_quaternion is the zero quaternion \(0, 0, 0, 0\) at frame 13")


def test_non_finite_key():
    bad = rig()
    fc = channels.of(bad).find("rotation_quaternion", index=3)
    fc.keyframe_points[1].co.y = math.nan
    fc.update()
    refuse(r"bad: rotation_quaternion\[3\] is nan at frame 9")


def test_pose_bone_refusals_name_the_bone():
    arm = scenes.armature("rig", ("XYZ",), FRAMES, QUATS)
    channels.of(arm).find('pose.bones["bone_XYZ"].rotation_euler', index=0).modifiers.new("NOISE")
    scenes.select_only(arm)
    refuse(r"rig: bone 'bone_XYZ': pose.bones\[\"bone_XYZ\"\].rotation_euler\[0\] has F-curve modifiers")


def test_linked_action_in_place():
    with tempfile.TemporaryDirectory() as d:
        lib = os.path.join(d, "lib.blend")
        src = scenes.keyed_object("src", "XYZ", FRAMES, QUATS)
        src.animation_data.action.name = "LibAction"
        src.animation_data.action.use_fake_user = True
        bpy.data.libraries.write(lib, {src.animation_data.action}, fake_user=True)
        bpy.ops.wm.read_homefile(use_empty=True)
        with bpy.data.libraries.load(lib, link=True) as (data_from, data_to):
            data_to.actions = ["LibAction"]
        linked = bpy.data.actions["LibAction"]
        assert linked.library is not None
        ob = bpy.data.objects.new("user", None)
        bpy.context.scene.collection.objects.link(ob)
        channels.assign(ob, linked)
        scenes.select_only(ob)
        refuse(r"user: action 'LibAction' is linked from .*lib.blend and cannot be edited in place", in_place=True)
        assert bpy.ops.rotblend.bake() == {"FINISHED"}  # into a local copy, which is fine
        assert ob.animation_data.action.library is None


def test_empty_selection():
    scenes.keyed_object("ob", "XYZ", FRAMES, QUATS)
    scenes.select_only()
    assert not bpy.ops.rotblend.bake.poll()
    before = state()
    with pytest.raises(RuntimeError, match="Select the objects"):
        bpy.ops.rotblend.bake()
    assert state() == before
    with pytest.raises(Refusal, match="Nothing to bake: select objects"):
        bake.bake(__import__("rotblend_addon").native.load(), [], BakeOptions())


def test_nothing_keyed():
    ob = bpy.data.objects.new("still", None)
    bpy.context.scene.collection.objects.link(ob)
    scenes.select_only(ob)
    refuse("Nothing to bake: none of the 1 chosen targets has rotation keys")


def test_bad_options_name_the_option():
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS)
    native = __import__("rotblend_addon").native.load()
    with pytest.raises(OptionError, match="scheme: 'squad' works only with method 'geodesic'"):
        bake.bake(native, [targets.Target(ob)], BakeOptions(method="euler", scheme="squad"))
    with pytest.raises(OptionError, match="method: unknown method 'slerp'"):
        bake.bake(native, [targets.Target(ob)], BakeOptions(method="slerp"))
    scenes.select_only(ob)
    refuse("'squad' works only with method 'geodesic'", method="quaternion", scheme="squad")


# -- one target never takes the others down

def test_one_key_no_key_and_disjoint_keys_are_holds_kept_as_blender_plays_them():
    good = scenes.keyed_object("good", "XYZ", FRAMES, QUATS)
    one = scenes.keyed("one", "XYZ", [(5, (0.1, 0.2, 0.3))])
    disjoint = scenes.keyed("disjoint", "XYZ", [(1, (0.4, 0.0, 0.0))], index=0)
    disjoint.rotation_euler = (0.4, -0.7, 0.0)
    disjoint.keyframe_insert("rotation_euler", index=1, frame=12)
    empty = scenes.keyed("empty", "XYZ", [(3, (0.2, 0.0, 0.0))], index=0)
    fc = channels.of(empty).find("rotation_euler", index=0)
    fc.keyframe_points.remove(fc.keyframe_points[0])
    arm = scenes.armature("rig", ("XYZ", "QUATERNION"), FRAMES, QUATS)
    lone = arm.pose.bones["bone_QUATERNION"]
    for i in range(4):
        curve = channels.of(arm).find(lone.path_from_id("rotation_quaternion"), index=i)
        for _ in list(curve.keyframe_points)[1:]:
            curve.keyframe_points.remove(curve.keyframe_points[1])
    kept = [one, disjoint, empty, arm]
    f = [x / 16 for x in range(-64, 46 * 16)]
    native = __import__("rotblend_addon").native.load()
    chosen = [targets.Target(good), *map(targets.Target, (one, disjoint, empty)),
              *(targets.Target(arm, b) for b in arm.pose.bones)]
    for options in (BakeOptions(), BakeOptions(tolerance=0.1)):
        before, keys = scenes.playback(kept, f), {o.name: scenes.snapshot(o.animation_data.action) for o in kept}
        r = bake.bake(native, chosen, options)
        held = {x["target"]: x["why"] for x in r["skipped"]}
        assert held == {"one": "one rotation key", "rig: bone 'bone_QUATERNION'": "one rotation key",
                        "empty": "no rotation keys"}, r["skipped"]
        assert "one: one rotation key (frame 5) in action 'oneAction': a hold, kept as Blender plays it" in r["notes"]
        t = {x["target"]: x for x in r["targets"]}
        assert t["good"]["written_channels"] == 3 and t["disjoint"]["written_channels"] == 0
        assert t["rig: bone 'bone_XYZ'"]["written_channels"] == 3
        for ob, b, a in zip(kept, before, scenes.playback(kept, f)):
            assert max(scenes.angle(x, y) for x, y in zip(b, a)) < 1e-6, ob.name
        for ob in (one, disjoint, empty):
            assert scenes.snapshot(ob.animation_data.action) == keys[ob.name], ob.name
        assert "1 skipped" not in report_mod.summary_line(r) and "3 skipped: no rotation keys, one rotation key" \
            in report_mod.summary_line(r)
        r = compare.compare(native, chosen, options)
        assert sorted(t["target"] for t in r["targets"]) == ["disjoint", "good", "rig: bone 'bone_XYZ'"]
    with pytest.raises(Refusal, match="Nothing to bake: none of the 1 chosen targets has rotation keys to blend: "
                                      "1 of them one key alone"):
        bake.bake(native, [targets.Target(one)], BakeOptions())


def test_targets_refused_alone_are_listed_and_the_rest_baked():
    good = scenes.keyed_object("good", "XYZ", FRAMES, QUATS)
    driven = scenes.keyed_object("driven", "QUATERNION", FRAMES, QUATS)
    channels.of(driven).remove(channels.of(driven).find("rotation_quaternion", index=2))
    driven.driver_add("rotation_quaternion", 2)
    muted = scenes.keyed("muted", "XYZ", [(1, (0, 0, 0)), (20, (d(80), d(50), 0)), (40, (d(-60), d(-30), 0))])
    channels.of(muted).find("rotation_euler", index=2).mute = True  # the rebake would turn it: refused at output
    native = __import__("rotblend_addon").native.load()
    keys = {o.name: scenes.snapshot(o.animation_data.action) for o in (driven, muted)}
    # strict: one refused, nothing baked, and the message says how to bake the rest
    before = state()
    with pytest.raises(Refusal, match=r"^driven: rotation_quaternion\[2\] has a driver.*\(and 1 more target refused\)"
                                      r"; strict: nothing baked \(without strict the other 1 is baked\)"):
        bake.bake(native, [targets.Target(o) for o in (good, driven, muted)], BakeOptions(strict=True))
    assert state() == before
    r = bake.bake(native, [targets.Target(o) for o in (good, driven, muted)], BakeOptions())
    assert [x["target"] for x in r["refused"]] == ["driven", "muted"]
    assert r["refused"][0]["why"].startswith("driven: rotation_quaternion[2] has a driver")
    assert r["refused"][1]["why"].startswith("muted: rotation_euler[2] is muted, and the rebake")
    assert [t["target"] for t in r["targets"]] == ["good"] and r["totals"]["targets"] == 1
    line = report_mod.summary_line(r)
    assert "2 refused, nothing written for them: driven: rotation_quaternion[2] has a driver" in line
    assert "(and 1 more)" in line
    for ob in (driven, muted):
        assert scenes.snapshot(ob.animation_data.action) == keys[ob.name] and ob.animation_data.action.name == \
            ob.name + "Action"
    # every one refused: nothing baked, the first refusal and a count
    with pytest.raises(Refusal, match=r"driven: rotation_quaternion\[2\] has a driver.*\(and 1 more target refused\)"):
        bake.bake(native, [targets.Target(o) for o in (driven, muted)], BakeOptions())
    r = compare.compare(native, [targets.Target(o) for o in (good, driven)], BakeOptions())
    assert [x["target"] for x in r["refused"]] == ["driven"]
    assert any(n.startswith("refused: driven") for n in r["notes"])


def test_the_sample_budget_refuses_the_bake_as_a_whole():
    good = scenes.keyed_object("good", "XYZ", FRAMES, QUATS)
    other = scenes.keyed_object("other", "XYZ", FRAMES, QUATS)
    before = state()
    with pytest.raises(Refusal, match="would pass the budget of 100 for the bake"):
        bake.bake(__import__("rotblend_addon").native.load(), [targets.Target(o) for o in (good, other)],
                  BakeOptions(max_samples=100))
    assert state() == before
