"""Run in Blender's real UI under Xvfb (see tests/CMakeLists.txt): an animator's day with the rotblend
panels of the 3D Viewport and the Graph Editor. Compare from the UI fills the table, which goes stale
when the settings change, after a bake and after an undo; a bake with a ghost leaves the ghost
unselected, and a second bake replaces the first copy (no `.rotblend.rotblend`, one ghost); the report
Text reads as text from its first line; an invalid combination draws its reason; the enum items read as
names; Frame Range starts from the scene's. Every step is drawn, and a screenshot saved. A draw() error
shows only as a traceback in Blender's output; the test fails on any. Args: SCREENSHOT.png"""
import math
import os
import sys
import time
import traceback

import bpy

sys.path[:0] = [os.environ["ROTBLEND_ADDON_DIR"], os.path.join(os.path.dirname(__file__), "..", "blender")]
import rotblend_addon  # noqa: E402
import scenes  # noqa: E402
from rotblend_addon.blender.targets import GHOST  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1]
DATA = os.path.join(os.path.dirname(__file__), "..", "data")
rotblend_addon.register()
# Blender 3.4 cannot switch sidebar tabs from Python: show the panels in the tabs open by default.
from rotblend_addon.blender import panels  # noqa: E402
for panel in reversed(panels.CLASSES):
    bpy.utils.unregister_class(panel)
for panel in panels.CLASSES:
    panel.bl_category = "Item" if panel.bl_space_type == "VIEW_3D" else "F-Curve"
    if getattr(panel, "bl_parent_id", None):  # the Graph Editor's subpanels open, so that each is drawn; the
        # 3D Viewport's closed, so that the screenshot shows its compare table
        panel.bl_options = set() if panel.bl_space_type == "GRAPH_EDITOR" or "compare" in panel.__name__ \
            else {"DEFAULT_CLOSED"}
    bpy.utils.register_class(panel)


# Every step waits for what it needs to have been drawn, never for a time: a first run (no shader
# cache, software OpenGL) or a slower Blender (4.3) draws its first frames seconds late, and a new
# editor gets its regions only when it is first drawn. Setting show_region_ui on a Graph Editor whose
# regions do not exist yet crashed Blender (exit 139): that was the flaky UI test.
drawn = {"VIEW_3D": 0, "GRAPH_EDITOR": 0}
handlers = [(space, space.draw_handler_add(lambda kind=kind: drawn.__setitem__(kind, drawn[kind] + 1), (),
                                           "WINDOW", "POST_PIXEL"))
            for space, kind in ((bpy.types.SpaceView3D, "VIEW_3D"), (bpy.types.SpaceGraphEditor, "GRAPH_EDITOR"))]
DEADLINE = 240.0  # seconds for the whole test, however slow the machine


def areas():
    win = bpy.context.window_manager.windows[0]
    return win, sorted(win.screen.areas, key=lambda a: -a.width * a.height)


def has_sidebar(area):
    return any(r.type == "UI" for r in area.regions)


def scene():
    """An empty file (which closes the splash screen; the UI it rebuilds is drawn before the next
    step) with the two keyed objects."""
    bpy.ops.wm.read_homefile(use_empty=True)
    frames, quats = scenes.key_rotations()
    obs = [scenes.keyed_object(f"ob_{m}", m, frames, quats, interpolation=i)
           for m, i in (("XYZ", "BEZIER"), ("QUATERNION", "LINEAR"))]
    scenes.select_only(*obs)


def graph_editor():
    areas()[1][1].type = "GRAPH_EDITOR"


def sidebars():
    for area in areas()[1]:
        if area.type in ("VIEW_3D", "GRAPH_EDITOR"):
            area.spaces.active.show_region_ui = True


def in_view3d(op, invoke=False, **props):
    """An operator run as the sidebar's buttons run it: in the 3D Viewport, with the panel's settings
    (invoke: as a click runs it, the bake then running on as a modal operator)."""
    from rotblend_addon.blender import properties
    s = bpy.context.scene.rotblend
    win, all_areas = areas()
    view3d = next(a for a in all_areas if a.type == "VIEW_3D")
    args = ("INVOKE_DEFAULT",) if invoke else ()
    with bpy.context.temp_override(window=win, area=view3d):
        got = op(*args, **dict({n: getattr(s, n) for n in properties.bake_properties()}, **props))
        assert got == ({"RUNNING_MODAL"} if invoke else {"FINISHED"}), got


def why_stale():
    from rotblend_addon.blender import table
    return table.why_stale(bpy.context.scene.rotblend)


def compare():
    in_view3d(bpy.ops.rotblend.compare)
    s = bpy.context.scene.rotblend
    assert len(s.compare_rows) == 2 and why_stale() is None, why_stale()
    assert sorted(r.target for r in s.compare_rows) == ["ob_QUATERNION", "ob_XYZ"]
    assert s.compare_actions and s.compare_frames == "frames 1-36", s.compare_frames
    assert bpy.data.texts["rotblend compare"].as_string().startswith("target")


def settings_change():
    s = bpy.context.scene.rotblend
    s.step = 0.5
    assert why_stale() == "the settings changed"
    s.step = 1.0
    assert why_stale() is None


def bake():
    """The Bake button with the panel's settings set as an animator sets them: scheme c2, a tolerance,
    a ghost."""
    s = bpy.context.scene.rotblend
    s.scheme, s.tolerance, s.ghost = "c2", math.radians(0.05), True  # shown as 0.05 degrees
    in_view3d(bpy.ops.rotblend.bake)
    obs = [o for o in bpy.context.scene.objects if o.animation_data and GHOST not in o]
    assert obs and all(o.animation_data.action.name.endswith(".rotblend") for o in obs)
    ghosts = [o for o in bpy.context.scene.objects if GHOST in o]
    assert len(ghosts) == 2 and not any(g.select_get() for g in ghosts)
    assert all(o.select_get() for o in obs)
    assert why_stale() == "baked since"
    text = bpy.data.texts["rotblend report"]
    assert text.as_string().startswith("rotblend: baked 2 targets") and text.current_line_index == 0
    assert "ob_XYZ ('ob_XYZAction' into 'ob_XYZAction.rotblend')" in text.as_string()


def bake_again():
    """The same Bake again, with another scheme: from the animator's keys, into the same copies."""
    bpy.context.scene.rotblend.scheme = "squad"
    in_view3d(bpy.ops.rotblend.bake)
    names = sorted(a.name for a in bpy.data.actions)
    assert names == ["ob_QUATERNIONAction", "ob_QUATERNIONAction.rotblend", "ob_XYZAction",
                     "ob_XYZAction.rotblend"], names
    assert len([o for o in bpy.context.scene.objects if GHOST in o]) == 2
    assert "baked again from" in bpy.data.texts["rotblend report"].as_string()


def compare_then_undo_a_bake():
    """Compare, Bake, Ctrl+Z: the table is back as the comparison left it, and says it may be stale.
    (An operator run from a script pushes no undo step; a click does, as undo_push does here.)"""
    win, all_areas = areas()
    view3d = next(a for a in all_areas if a.type == "VIEW_3D")
    for op in (bpy.ops.rotblend.compare, bpy.ops.rotblend.bake):
        in_view3d(op)
        with bpy.context.temp_override(window=win, screen=win.screen, area=view3d):
            bpy.ops.ed.undo_push(message=op.idname())
    assert why_stale() == "baked since"
    with bpy.context.temp_override(window=win, screen=win.screen, area=view3d):
        assert bpy.ops.ed.undo.poll(), "nothing to undo"
        bpy.ops.ed.undo()
    assert len(bpy.context.scene.rotblend.compare_rows) == 2
    assert why_stale() == "undo or redo since", why_stale()


def bake_from_the_panel():
    """The Bake button as a click runs it (invoke): step by step, the progress in the status bar."""
    from rotblend_addon.blender import operators
    bpy.context.scene.rotblend.scheme = "catmull_rom"
    in_view3d(bpy.ops.rotblend.bake, invoke=True)
    assert operators.LAST_BAKE["end"] is None  # running: the UI goes on drawing


def bake_from_the_panel_done():
    from rotblend_addon.blender import operators
    phases = [step[0] for step in operators.LAST_BAKE["steps"]]
    assert phases[0] == "reading" and phases[-1] == "writing", phases
    assert phases.index("resampling") < phases.index("fitting") < phases.index("writing")
    assert "baked again from" in bpy.data.texts["rotblend report"].as_string()


def bake_and_escape():
    """The CMU clip, every 8th key, with a tolerance: Bake from the panel, and Esc at once. The Esc
    is read before the bake's first step (its timer's first event comes after): it stops the bake
    with nothing changed. (test_bake stops one in the middle of its fitting the same way.)"""
    from rotblend_addon.blender import importers, operators
    for ob in list(bpy.data.objects):  # the same UI (its editors), a scene of its own
        bpy.data.objects.remove(ob)
    importers.open_input(os.path.join(DATA, "cmu_131_01.bvh"), None)
    importers.rekey_rotations(8)
    rig = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    scenes.select_only(rig)
    state["keys"] = {a.name: scenes.snapshot(a) for a in bpy.data.actions}
    bpy.context.scene.rotblend.tolerance = math.radians(0.1)
    in_view3d(bpy.ops.rotblend.bake, invoke=True)
    assert operators.LAST_BAKE["end"] is None
    areas()[0].event_simulate(type="ESC", value="PRESS")


def escaped():
    """Esc stopped the bake before it wrote: nothing changed."""
    from rotblend_addon.blender import operators
    assert not any(step[0] == "writing" for step in operators.LAST_BAKE["steps"]), operators.LAST_BAKE["steps"]
    assert {a.name: scenes.snapshot(a) for a in bpy.data.actions} == state["keys"]  # no copy either
    rig = next(o for o in bpy.context.scene.objects if o.type == "ARMATURE")
    assert not rig.animation_data.action.name.endswith(".rotblend")


def invalid():
    """Squad with method quaternion: the panel says why and greys the buttons; a click would fail."""
    from rotblend_addon.blender import operators
    s = bpy.context.scene.rotblend
    s.method, s.scheme = "quaternion", "squad"
    assert "works only with method 'geodesic'" in operators.settings_problem(s)


def labels_and_range():
    s = bpy.context.scene.rotblend
    s.method, s.scheme = "geodesic", "catmull_rom"
    items = {p: {i.identifier: i.name for i in s.bl_rna.properties[p].enum_items} for p in ("scheme", "timing",
                                                                                         "quaternion_turns")}
    assert items["scheme"]["catmull_rom"] == "Catmull-Rom" and items["scheme"]["c2"] == "C2 Interpolating"
    assert items["timing"]["keys"] != items["quaternion_turns"]["keys"]
    bpy.context.scene.frame_start, bpy.context.scene.frame_end = 5, 30
    s.use_frame_range = True
    assert (s.frame_start, s.frame_end) == (5.0, 30.0)
    for area in areas()[1]:  # every subpanel open, to be drawn
        if area.type in ("VIEW_3D", "GRAPH_EDITOR"):
            for region in area.regions:
                if region.type == "UI":
                    region.tag_redraw()


def compare_in_range():
    """Compare once more (frames 5-30 now), for the screenshot: a table that is current."""
    in_view3d(bpy.ops.rotblend.compare)
    assert why_stale() is None and bpy.context.scene.rotblend.compare_frames == "frames 5-30"


def shoot():
    bpy.ops.screen.screenshot(filepath=out)


def bake_ended():
    from rotblend_addon.blender import operators
    return operators.LAST_BAKE["end"] is not None


def quit():
    for space, h in handlers:
        space.draw_handler_remove(h, "WINDOW")
    print("PANELS DRAWN")
    bpy.ops.wm.quit_blender()


def graph_ready():
    return any(a.type == "GRAPH_EDITOR" and has_sidebar(a) for a in areas()[1]) and drawn["GRAPH_EDITOR"] > 0


# (what must hold before the step, the step); each step also waits for two more frames of both editors
STEPS = [(lambda: drawn["VIEW_3D"] > 0, scene), (lambda: True, graph_editor), (graph_ready, sidebars),
         (lambda: True, compare), (lambda: True, settings_change), (lambda: True, bake),
         (lambda: True, bake_again), (lambda: True, compare_then_undo_a_bake),
         (lambda: True, bake_from_the_panel), (bake_ended, bake_from_the_panel_done), (lambda: True, invalid),
         (lambda: True, labels_and_range), (lambda: True, compare_in_range), (lambda: True, shoot),
         (lambda: True, bake_and_escape),
         (bake_ended, escaped), (lambda: True, quit)]
state = {"step": 0, "since": dict(drawn), "t0": time.monotonic()}


def run():
    step = state["step"]
    if time.monotonic() - state["t0"] > DEADLINE:
        print(f"FAILED: the UI did not get to step {step} ({STEPS[step][1].__name__}) in {DEADLINE:g} s; drawn {drawn}")
        bpy.ops.wm.quit_blender()
        return None
    for area in areas()[1]:
        area.tag_redraw()  # Blender draws when something asks it to; these steps ask every tick
    ready, action = STEPS[step]
    redrawn = all(drawn[k] - state["since"][k] >= 2 for k in drawn if state["since"][k] or k == "VIEW_3D")
    if not (ready() and (step == 0 or redrawn)):
        return 0.1
    try:
        action()
    except Exception:  # a failed step ends the test at once, with its traceback (run.sh fails on it)
        traceback.print_exc()
        print(f"FAILED: step {action.__name__}")
        bpy.ops.wm.quit_blender()
        return None
    print(f"step {action.__name__}: ok")
    state["step"], state["since"] = step + 1, dict(drawn)
    return 0.1 if step + 1 < len(STEPS) else None


bpy.app.timers.register(run, first_interval=0.1, persistent=True)
