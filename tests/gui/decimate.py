"""Blender's own Decimate (Graph Editor, Allowed Change) beside rotblend's --tolerance, on the same
per-frame bake. Run in Blender's real UI under Xvfb (the operator needs a Graph Editor):

    xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --python tests/gui/decimate.py
(scripts/bench.sh runs it where xvfb-run is; tests/bench/fit_keys.py has the scenes.) For each scene:
rotblend bakes a key every frame; Decimate thins a copy of that bake at several margins (in channel
units, each channel on its own), rotblend fits the scene at several tolerances; for each, the keys
(F-curve points of the rotation channels) and the largest angle at any frame between Blender's
playback of the keys and the per-frame bake (read with fcurve.evaluate). Prints a table; asserts
nothing."""
import os
import sys
import traceback

import bpy
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path[:0] = [os.environ.get("ROTBLEND_ADDON_DIR", os.path.join(ROOT, "build", "addon")),
                os.path.join(ROOT, "tests", "blender"), os.path.join(ROOT, "tests", "bench")]
import channels  # noqa: E402
from rotblend_addon import native  # noqa: E402
from rotblend_addon.blender import bake, importers, targets  # noqa: E402
from rotblend_addon.core.options import BakeOptions  # noqa: E402

rb = native.load()
MARGINS = (0.0005, 0.001, 0.005)
TOLERANCES = (0.05, 0.1, 0.2)


def rotation_curves(ob):
    """{(holder path, mode): [F-curves]} of every rotation in ob's action."""
    out = {}
    holders = [ob] + (list(ob.pose.bones) if ob.pose else [])
    for h in holders:
        mode = h.rotation_mode
        prop = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}.get(mode, "rotation_euler")
        path = h.path_from_id(prop) if h != ob else prop
        curves = [channels.of(ob.animation_data.action).find(path, index=c) for c in range(4 if mode in (
            "QUATERNION", "AXIS_ANGLE") else 3)]
        if all(curves):
            out[(path, mode)] = curves
    return out


def played(obs, frames):
    """{(object, path): (F, 4) quaternions} of Blender's playback of each rotation at frames."""
    out = {}
    for ob in obs:
        for (path, mode), curves in rotation_curves(ob).items():
            v = np.array([[fc.evaluate(f) for fc in curves] for f in frames])
            out[(ob.name, path)] = v if mode == "QUATERNION" else (
                rb.axis_angles_to_quats(v) if mode == "AXIS_ANGLE" else rb.eulers_to_quats(v, mode))
    return out


def keys(obs):
    return sum(len(fc.keyframe_points) for ob in obs for curves in rotation_curves(ob).values() for fc in curves)


def worst(a, b):
    return max(float(np.degrees(rb.rotation_angles(a[k], b[k])).max()) for k in a)


def graph_editor():
    win = bpy.context.window_manager.windows[0]
    area = max(win.screen.areas, key=lambda a: a.width * a.height)
    area.type = "GRAPH_EDITOR"
    area.spaces[0].dopesheet.show_only_selected = False
    return win, area, next(r for r in area.regions if r.type == "WINDOW")


def decimate(obs, margin):
    win, area, region = graph_editor()
    with bpy.context.temp_override(window=win, area=area, region=region):
        bpy.ops.graph.select_all(action="SELECT")
        bpy.ops.graph.decimate(mode="ERROR", remove_error_margin=margin)


def cmu():
    """The CMU clip as quaternions; the BVH importer's operators want a window and an area."""
    bpy.ops.wm.read_homefile(use_empty=True)
    win = bpy.context.window_manager.windows[0]
    area = max(win.screen.areas, key=lambda a: a.width * a.height)
    with bpy.context.temp_override(window=win, area=area, screen=win.screen):
        importers.open_input(os.path.join(ROOT, "tests", "data", "cmu_131_01.bvh"), "QUATERNION")


def scene_rows(name, build):
    build()
    obs = [o for o in bpy.context.scene.objects if o.animation_data and o.animation_data.action]
    for o in obs:
        o.select_set(True)
    originals = {o.name: o.animation_data.action for o in obs}
    bake.bake(rb, targets.from_names(), BakeOptions())
    per_frame_actions = {o.name: o.animation_data.action for o in obs}
    start = min(min(fc.range()[0] for c in rotation_curves(o).values() for fc in c) for o in obs)
    end = max(max(fc.range()[1] for c in rotation_curves(o).values() for fc in c) for o in obs)
    frames = np.arange(start, end + 0.5, 1.0)
    wanted, per_frame = played(obs, frames), keys(obs)
    print(f"{name}: a key every frame: {per_frame:,} keys")
    for margin in MARGINS:
        for o in obs:
            channels.assign(o, per_frame_actions[o.name].copy())
        decimate(obs, margin)
        print(f"  Blender Decimate, margin {margin:<7g} {keys(obs):>8,} keys (1/{per_frame / keys(obs):4.1f})  "
              f"{worst(played(obs, frames), wanted):.4f} degrees off")
    for tolerance in TOLERANCES:
        for o in obs:
            channels.assign(o, originals[o.name])
        bake.bake(rb, targets.from_names(), BakeOptions(tolerance=tolerance))
        print(f"  rotblend --tolerance {tolerance:<5g}    {keys(obs):>8,} keys (1/{per_frame / keys(obs):4.1f})  "
              f"{worst(played(obs, frames), wanted):.4f} degrees off")


def run():
    try:
        import fit_keys  # the benchmark's scenes (it runs nothing on import)
        scene_rows("hand-keyed scene", fit_keys.hand_keyed)
        scene_rows("CMU clip as quaternions", cmu)
    except Exception:
        traceback.print_exc()
    sys.stdout.flush()
    os._exit(0)  # Blender 3.4 crashes quitting from a timer after these file loads; all is printed


bpy.app.timers.register(run, first_interval=1.0)
