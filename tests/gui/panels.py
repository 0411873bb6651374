"""Run in Blender's real UI under Xvfb (see tests/CMakeLists.txt): draws the rotblend panels of the 3D
Viewport and the Graph Editor, with the compare table filled by the operator run from the UI, and
saves a screenshot. A draw() error shows only here, as a traceback in Blender's output; the test
fails on any. Args: SCREENSHOT.png"""
import os
import sys
import time

import bpy

sys.path[:0] = [os.environ["ROTBLEND_ADDON_DIR"], os.path.join(os.path.dirname(__file__), "..", "blender")]
import rotblend_addon  # noqa: E402
import scenes  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1]
rotblend_addon.register()
# Blender 3.4 cannot switch sidebar tabs from Python: show the panels in the tabs open by default.
for panel, tab in ((bpy.types.VIEW3D_PT_rotblend, "Item"), (bpy.types.GRAPH_PT_rotblend, "F-Curve")):
    bpy.utils.unregister_class(panel)
    panel.bl_category = tab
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


def compare():
    win, all_areas = areas()
    view3d = next(a for a in all_areas if a.type == "VIEW_3D")
    with bpy.context.temp_override(window=win, area=view3d):
        assert bpy.ops.rotblend.compare() == {"FINISHED"}
    assert len(bpy.context.scene.rotblend.compare_rows) == 2


def bake():
    """The Bake button with the panel's settings set as an animator sets them: scheme c2, a tolerance."""
    from rotblend_addon.blender import properties
    s = bpy.context.scene.rotblend
    s.scheme, s.tolerance = "c2", 0.05
    win, all_areas = areas()
    view3d = next(a for a in all_areas if a.type == "VIEW_3D")
    with bpy.context.temp_override(window=win, area=view3d):
        assert bpy.ops.rotblend.bake(**{n: getattr(s, n) for n in properties.bake_properties()}) == {"FINISHED"}
    obs = [o for o in bpy.context.scene.objects if o.animation_data]
    assert obs and all(o.animation_data.action.name.endswith(".rotblend") for o in obs)


def shoot():
    for space, h in handlers:
        space.draw_handler_remove(h, "WINDOW")
    bpy.ops.screen.screenshot(filepath=out)
    print("PANELS DRAWN")
    bpy.ops.wm.quit_blender()


def graph_ready():
    return any(a.type == "GRAPH_EDITOR" and has_sidebar(a) for a in areas()[1]) and drawn["GRAPH_EDITOR"] > 0


# (what must hold before the step, the step); each step also waits for two more frames of both editors
STEPS = [(lambda: drawn["VIEW_3D"] > 0, scene), (lambda: True, graph_editor), (graph_ready, sidebars),
         (lambda: True, compare), (lambda: True, bake), (lambda: True, shoot)]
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
    action()
    state["step"], state["since"] = step + 1, dict(drawn)
    return 0.1 if step + 1 < len(STEPS) else None


bpy.app.timers.register(run, first_interval=0.1, persistent=True)
