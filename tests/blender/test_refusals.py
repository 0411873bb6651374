"""Each refusal changes nothing and says what and where."""
import math
import os
import tempfile

import bpy
import pytest

import channels
import scenes
from rotblend_addon.blender import bake, targets
from rotblend_addon.core.checks import Refusal
from rotblend_addon.core.options import BakeOptions, OptionError

FRAMES, QUATS = scenes.key_rotations()


def state():
    """Everything a bake could change: every action's keys, assignments, modes, the action list."""
    return ({a.name: scenes.snapshot(a) for a in bpy.data.actions},
            {o.name: (o.animation_data.action.name if o.animation_data and o.animation_data.action else None,
                      o.rotation_mode, tuple(b.rotation_mode for b in o.pose.bones) if o.pose else ())
             for o in bpy.data.objects},
            sorted((a.name, a.use_fake_user) for a in bpy.data.actions))


def refuse(match, **props):
    before = state()
    with pytest.raises(RuntimeError, match=match):
        bpy.ops.rotblend.bake(**props)
    assert state() == before


def rig():
    """A good object and a bad one: the refusal must come before the good one is baked."""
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
