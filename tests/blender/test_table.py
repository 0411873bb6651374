"""The panel's compare table (blender/table.py), headless: what it says it measured, when it goes stale
(keys, settings, a file opened), and steps shown as steps, not as corners. tests/gui/panels.py draws
it in the real UI."""
import os
import tempfile

import bpy

import channels
import scenes
from rotblend_addon.blender import table

FRAMES, QUATS = scenes.key_rotations()


def compared():
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, "BEZIER")
    stepped = scenes.keyed_object("stepped", "XYZ", FRAMES, QUATS, "CONSTANT")
    scenes.select_only(ob, stepped)
    assert bpy.ops.rotblend.compare() == {"FINISHED"}
    return bpy.context.scene.rotblend, ob, stepped


def test_the_table_says_what_it_measured_and_shows_steps_as_steps():
    s, ob, stepped = compared()
    rows = {r.target: r for r in s.compare_rows}
    assert set(rows) == {"ob", "stepped"} and s.compare_actions.split("\n") == ["obAction", "steppedAction"]
    assert s.compare_frames == f"frames {FRAMES[0]:g}-{FRAMES[-1]:g}"
    assert s.compare_settings == "Geodesic Catmull-Rom, Blender's Timing, step 1" and table.why_stale(s) is None
    # a stepped target: Blender's jump at each step is kept, and is no corner of the bake's
    report = __import__("json").loads(bpy.data.texts["rotblend compare.json"].as_string())
    c = next(t["compare"] for t in report["targets"] if t["target"] == "stepped")
    assert c["max_corner_blender"] > 10 and c["max_corner_changed_blender"] is None
    assert rows["stepped"].steps == len(FRAMES) - 1 and rows["stepped"].corner_blender == 0.0
    assert rows["stepped"].unchanged and not rows["ob"].unchanged
    assert rows["ob"].corner_blender > 0.0 and rows["ob"].acceleration_rebaked > 0.0


def test_the_table_goes_stale_when_keys_settings_or_the_file_change():
    s, ob, stepped = compared()
    s.scheme = "bspline"
    assert table.why_stale(s) == "the settings changed"
    s.scheme = "catmull_rom"
    s.tangents = "scheme"
    assert table.why_stale(s) == "the settings changed"
    assert bpy.ops.rotblend.compare(tangents="scheme") == {"FINISHED"}  # tangents not the default are named
    assert s.compare_settings == "Geodesic Catmull-Rom, Scheme's Own Tangents, Blender's Timing, step 1"
    s.tangents = "clamped"
    assert bpy.ops.rotblend.compare() == {"FINISHED"}
    s.ghost = True  # what is written, not what is measured
    assert table.why_stale(s) is None
    kp = channels.of(ob).find("rotation_euler", index=0).keyframe_points[1]
    kp.co.y += 0.2
    bpy.context.view_layer.update()
    assert table.why_stale(s) == "the keys of 'obAction' changed"
    assert bpy.ops.rotblend.compare() == {"FINISHED"} and table.why_stale(s) is None
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "t.blend")
        bpy.ops.wm.save_as_mainfile(filepath=path)
        assert table.why_stale(s) == "another file"  # the comparison was of the unsaved file
        assert bpy.ops.rotblend.compare() == {"FINISHED"} and table.why_stale(s) is None
        bpy.ops.wm.save_mainfile()
        bpy.ops.wm.open_mainfile(filepath=path)
        s = bpy.context.scene.rotblend
        assert len(s.compare_rows) == 2 and table.why_stale(s) == "measured before the file was opened"
    # a bake marks it too
    scenes.select_only(*[o for o in bpy.context.scene.objects])
    assert bpy.ops.rotblend.compare() == {"FINISHED"} and table.why_stale(s) is None
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    assert table.why_stale(s) == "baked since"
