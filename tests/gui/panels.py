"""Run in Blender's real UI under Xvfb (see tests/CMakeLists.txt): draws the rotblend panels of the 3D
Viewport and the Graph Editor, with the compare table filled by the operator run from the UI, and
saves a screenshot. A draw() error shows only here, as a traceback in Blender's output; the test
fails on any. Args: SCREENSHOT.png"""
import os
import sys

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


def scene():
    bpy.ops.wm.read_homefile(use_empty=True)
    frames, quats = scenes.key_rotations()
    obs = [scenes.keyed_object(f"ob_{m}", m, frames, quats, interpolation=i)
           for m, i in (("XYZ", "BEZIER"), ("QUATERNION", "LINEAR"))]
    scenes.select_only(*obs)


def editors():
    """Step 1: a second editor, the Graph Editor. Its new space gets its regions only when the window
    next redraws, so its sidebar is opened in the next step, not here (doing both in one step crashed
    Blender now and then, exit 139)."""
    win = bpy.context.window_manager.windows[0]
    areas = sorted(win.screen.areas, key=lambda a: -a.width * a.height)
    areas[1].type = "GRAPH_EDITOR"


def show():
    win = bpy.context.window_manager.windows[0]
    areas = sorted(win.screen.areas, key=lambda a: -a.width * a.height)
    assert areas[1].type == "GRAPH_EDITOR" or any(a.type == "GRAPH_EDITOR" for a in areas)
    for area in areas:
        if area.type in ("VIEW_3D", "GRAPH_EDITOR"):
            area.spaces.active.show_region_ui = True
    view3d = next(a for a in areas if a.type == "VIEW_3D")
    with bpy.context.temp_override(window=win, area=view3d):
        assert bpy.ops.rotblend.compare() == {"FINISHED"}
    assert len(bpy.context.scene.rotblend.compare_rows) == 2
    bpy.app.timers.register(shoot, first_interval=1.5, persistent=True)


def shoot():
    bpy.ops.screen.screenshot(filepath=out)
    print("PANELS DRAWN")
    bpy.ops.wm.quit_blender()


bpy.app.timers.register(scene, first_interval=0.5)
bpy.app.timers.register(editors, first_interval=2.0, persistent=True)
bpy.app.timers.register(show, first_interval=3.0, persistent=True)
