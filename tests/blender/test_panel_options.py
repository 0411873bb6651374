"""The panel's options as the operator takes them (blender/properties.py): which actions (active, all,
a named one, the command line's --action and --all-actions), the tolerance as an angle, strict."""
import json
import math

import bpy
import pytest

import scenes

FRAMES, QUATS = scenes.key_rotations()


def rig_with_a_strip():
    """An object whose active action is its own and whose NLA strip plays another."""
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, "BEZIER")
    other = scenes.keyed_object("other", "XYZ", FRAMES, QUATS[::-1], "BEZIER")
    walk = other.animation_data.action
    walk.name = "walk"
    track = ob.animation_data.nla_tracks.new()
    track.strips.new("walk", 1, walk)
    bpy.data.objects.remove(other)
    scenes.select_only(ob)
    return ob


def baked(**props):
    assert bpy.ops.rotblend.bake(**props) == {"FINISHED"}
    return json.loads(bpy.data.texts["rotblend report.json"].as_string())


@pytest.mark.parametrize("props,actions", [({}, ["obAction"]), ({"bake_actions": "ALL"}, ["obAction", "walk"]),
                                           ({"bake_actions": "NAMED", "action": "walk"}, ["walk"])])
def test_the_actions_to_bake(props, actions):
    ob = rig_with_a_strip()
    r = baked(**props)
    assert r["actions"]["baked"] == actions
    assert r["options"]["all_actions"] == (props.get("bake_actions") == "ALL")
    strip = ob.animation_data.nla_tracks[0].strips[0]
    assert strip.action.name == ("walk.rotblend" if "walk" in actions else "walk")
    assert ob.animation_data.action.name == ("obAction.rotblend" if "obAction" in actions else "obAction")


def test_a_named_action_must_be_named_and_be_the_targets():
    rig_with_a_strip()
    with pytest.raises(RuntimeError, match="actions: an action's name is empty"):
        bpy.ops.rotblend.bake(bake_actions="NAMED", action="")
    with pytest.raises(RuntimeError, match="no action named 'run' on the chosen targets"):
        bpy.ops.rotblend.bake(bake_actions="NAMED", action="run")


def test_the_tolerance_is_an_angle_and_the_bake_takes_degrees():
    rig_with_a_strip()
    prop = bpy.ops.rotblend.bake.get_rna_type().properties["tolerance"]
    assert prop.subtype == "ANGLE"
    r = baked(tolerance=math.radians(0.1))
    assert r["options"]["tolerance"] == pytest.approx(0.1, rel=1e-6)
    assert r["totals"]["fit"]["tolerance_deg"] == pytest.approx(0.1, rel=1e-6)
    assert r["totals"]["fit"]["max_angle_deg"] <= 0.1
