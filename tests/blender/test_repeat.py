"""Baking again: a second bake is made from the animator's keys (the source action the first bake's copy
records), replaces the first copy, never stacks `.rotblend.rotblend`, and never throws away keys the
animator edited in the copy."""
import json

import bpy
import pytest

import scenes
from rotblend_addon.blender import bake, earlier, targets
from rotblend_addon.core.options import BakeOptions

FRAMES, QUATS = scenes.key_rotations()


def report():
    return json.loads(bpy.data.texts["rotblend report.json"].as_string())


def rig():
    """An armature with a quaternion bone and an Euler bone, and an object, all keyed; all selected."""
    arm = scenes.armature("rig", ["QUATERNION", "XYZ"], FRAMES, QUATS, interpolation="BEZIER")
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, interpolation="BEZIER")
    scenes.select_only(arm, ob)
    return arm, ob


def played_actions():
    return sorted(a.name for a in bpy.data.actions)


@pytest.mark.parametrize("second", [{}, {"scheme": "bspline"}, {"in_place": True}])
def test_a_second_bake_is_made_from_the_source_and_replaces_the_first(second):
    arm, ob = rig()
    sources = {o.name: o.animation_data.action for o in (arm, ob)}
    originals = {name: scenes.snapshot(a) for name, a in sources.items()}
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    first = {o.name: o.animation_data.action.name for o in (arm, ob)}
    assert all(n.endswith(".rotblend") and not n.endswith(".rotblend.rotblend") for n in first.values())
    assert bpy.ops.rotblend.bake(**second) == {"FINISHED"}
    r = report()
    # the same names, the same actions in the file: the first copies are gone, their names taken over
    assert {o.name: o.animation_data.action.name for o in (arm, ob)} == first
    assert played_actions() == sorted(list(first.values()) + [a.name for a in sources.values()])
    assert not any(".rotblend.rotblend" in a.name for a in bpy.data.actions)
    for o in (arm, ob):
        copy = o.animation_data.action
        assert earlier.source_of(copy) == sources[o.name]  # the copy says what it was made from
        assert scenes.snapshot(sources[o.name]) == originals[o.name]  # the animator's keys untouched
    assert sorted(c["replaces"] for c in r["actions"]["copies"]) == sorted(first.values())
    assert sum("baked again from" in n for n in r["notes"]) == 2
    # made from the source: exactly what one bake of the source with these settings writes
    again = {o.name: scenes.snapshot(o.animation_data.action) for o in (arm, ob)}
    bpy.ops.wm.read_homefile(use_empty=True)
    arm, ob = rig()
    assert bpy.ops.rotblend.bake(**{k: v for k, v in second.items() if k != "in_place"}) == {"FINISHED"}
    assert {o.name: scenes.snapshot(o.animation_data.action) for o in (arm, ob)} == again


def test_a_copy_edited_since_its_bake_is_never_replaced_unasked():
    arm, ob = rig()
    source = ob.animation_data.action
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    copy = ob.animation_data.action
    fc = next(f for f in copy.fcurves if f.data_path == "rotation_euler") if hasattr(copy, "fcurves") else \
        next(f for f in earlier.fcurves.every_curve(copy) if f.data_path == "rotation_euler")
    kp = fc.keyframe_points[len(fc.keyframe_points) // 2]
    frame, value = kp.co.x, kp.co.y + 0.3
    kp.co.y += 0.3  # the animator's edit
    kp.handle_left.y += 0.3
    kp.handle_right.y += 0.3
    edited = scenes.snapshot(copy)
    assert bpy.ops.rotblend.bake() == {"FINISHED"}  # the rig is baked again; the edited object refused alone
    r = report()
    assert [x["target"] for x in r["refused"]] == ["ob"]
    assert "edited since" in r["refused"][0]["why"] and "in place" in r["refused"][0]["why"]
    assert ob.animation_data.action == copy and scenes.snapshot(copy) == edited
    assert earlier.source_of(arm.animation_data.action) is not None
    # in place, the edited keys are baked where they are, and the copy is the animator's action now
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(in_place=True) == {"FINISHED"}
    assert ob.animation_data.action == copy and earlier.source_of(copy) is None
    assert bpy.data.actions.get(source.name) == source
    # a key every frame: nothing between them to mend, the edit kept bit for bit
    assert scenes.snapshot(copy) == edited and abs(fc.evaluate(frame) - value) < 1e-6
    assert report()["targets"][0]["keys_written"] == 0


def test_a_copy_whose_source_is_gone_is_baked_as_it_is_without_stacking_names():
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, interpolation="BEZIER")
    scenes.select_only(ob)
    source = ob.animation_data.action
    name = source.name
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    copy = ob.animation_data.action
    bpy.data.actions.remove(source)
    assert earlier.source_of(copy) is None
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    new = ob.animation_data.action
    assert new != copy and new.name.startswith(name + ".rotblend") and ".rotblend.rotblend" not in new.name
    assert earlier.source_of(new) == copy


def test_a_second_bake_with_a_ghost_keeps_one_ghost_playing_the_source():
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, interpolation="BEZIER")
    scenes.select_only(ob)
    source = ob.animation_data.action
    for _ in range(2):
        scenes.select_only(ob)
        assert bpy.ops.rotblend.bake(ghost=True) == {"FINISHED"}
    ghosts = [o for o in bpy.data.objects if targets.GHOST in o]
    assert [g.name for g in ghosts] == ["ob.original"]
    assert ghosts[0].animation_data.action == source
    assert ob.animation_data.action.name == source.name + ".rotblend"


def test_naming_the_source_bakes_the_copy_that_plays_it(native):
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, interpolation="BEZIER")
    scenes.select_only(ob)
    name = ob.animation_data.action.name
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    r = bake.bake(native, targets.from_names(["ob"]), BakeOptions(actions=(name,)))
    assert r["actions"]["baked"] == [name] and ob.animation_data.action.name == name + ".rotblend"
    assert not any(x["action"] == name + ".rotblend" for x in r["actions"]["left_out"])
