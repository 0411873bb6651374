"""The demo, run in headless Blender by scripts/demo.sh: a small rig whose keys show Blender's troubles,
compared with and baked by rotblend (default method and scheme). Writes OUT/demo.blend (the rebaked
rig beside a ghost playing the original), OUT/report.json, OUT/compare.png, and prints a table.

    blender -b --factory-startup --python scripts/demo.py -- OUT"""
import math
import os
import sys

import bpy
from mathutils import Quaternion

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.environ.get("ROTBLEND_ADDON_DIR", os.path.join(ROOT, "build", "addon")))
from rotblend_addon import native  # noqa: E402
from rotblend_addon.blender import bake, compare, targets  # noqa: E402
from rotblend_addon.core import options, plot, report  # noqa: E402



def axis(x, y, z):
    return Quaternion((x, y, z), 1.0).axis  # a unit axis


BONES = {
    # name: (rotation mode, key frames, key rotations, interpolation), each one of Blender's troubles
    "large_angles": ("QUATERNION", [1, 25, 49, 73, 97],
                     [Quaternion(), Quaternion(axis(0, 0, 1), math.radians(150)),
                      Quaternion(axis(1, 0, 1), math.radians(160)), Quaternion(axis(0, 1, 0), math.radians(-140)),
                      Quaternion()], "BEZIER"),
    "uneven_keys": ("QUATERNION", [1, 9, 17, 49, 97],
                    [Quaternion(axis(0, 0.3, 1), math.radians(a)) for a in (0, 30, 60, 120, 170)], "LINEAR"),
    "sign_flip": ("QUATERNION", [1, 33, 65, 97],
                  [Quaternion(axis(1, 0, 0), math.radians(a)) * (-1 if n == 2 else 1)
                   for n, a in enumerate((0, 60, 120, 170))], "LINEAR"),
    "euler_bone": ("XYZ", [1, 25, 49, 73, 97],
                   [Quaternion(axis(1, 1, 0), math.radians(a)) for a in (0, 120, 200, 80, 10)], "BEZIER"),
}


def build_rig():
    bpy.ops.wm.read_homefile(use_empty=True)
    scene = bpy.context.scene
    scene.frame_start, scene.frame_end = 1, 97
    arm = bpy.data.armatures.new("demo_rig")
    rig = bpy.data.objects.new("demo_rig", arm)
    scene.collection.objects.link(rig)
    bpy.context.view_layer.objects.active = rig
    bpy.ops.object.mode_set(mode="EDIT")
    for n, name in enumerate(BONES):
        b = arm.edit_bones.new(name)
        b.head, b.tail = (1.5 * n, 0, 0), (1.5 * n, 0, 1.2)
    bpy.ops.object.mode_set(mode="OBJECT")
    for name, (mode, frames, quats, _) in BONES.items():
        pb = rig.pose.bones[name]
        pb.rotation_mode = mode
        prev = None
        for f, q in zip(frames, quats):
            if mode == "QUATERNION":
                pb.rotation_quaternion = q
            else:
                pb.rotation_euler = q.to_euler(mode, prev) if prev else q.to_euler(mode)
                prev = pb.rotation_euler.copy()
            pb.keyframe_insert("rotation_quaternion" if mode == "QUATERNION" else "rotation_euler", frame=f,
                               group=name)
    for fc in rig.animation_data.action.fcurves:
        bone = fc.data_path.split('"')[1]
        for kp in fc.keyframe_points:
            kp.interpolation = BONES[bone][3]
    rig.animation_data.action.name = "demo_original"
    for name in BONES:  # something to see: a long box on each bone
        bpy.ops.mesh.primitive_cube_add(size=1)
        box = bpy.context.active_object
        box.name = f"{name}_box"
        box.scale = (0.15, 0.6, 0.15)
        box.parent, box.parent_type, box.parent_bone = rig, "BONE", name
        box.location = (0, -0.6, 0)  # along the bone, from its head
    return rig


def main():
    os.makedirs(OUT, exist_ok=True)
    mod = native.load()
    build_rig()
    chosen = targets.from_names(["demo_rig"], list(BONES))
    compared = compare.compare(mod, chosen, options.BakeOptions(step=0.25))  # between frames too
    baked = bake.bake(mod, chosen, options.BakeOptions(ghost=True))
    compared["bake"] = {k: baked[k] for k in ("options", "totals", "ghosts")}
    w, h, drawn = plot.write_plot(compared, os.path.join(OUT, "compare.png"), count=len(BONES))
    compared["plot"] = {"path": "compare.png", "width": w, "height": h, "targets": drawn}
    report.write_json(compared, os.path.join(OUT, "report.json"))
    bpy.ops.wm.save_as_mainfile(filepath=os.path.abspath(os.path.join(OUT, "demo.blend")))
    print()
    print("Blender's own interpolation against rotblend's (geodesic / catmull_rom), sampled every 1/4 frame:")
    print("\n".join(report.compare_lines(compared)))
    print()
    print(report.summary_line(baked) + f"; ghost of the original: {', '.join(baked['ghosts'])}")
    print(f"wrote {OUT}/demo.blend (rebaked rig beside the original), {OUT}/report.json, {OUT}/compare.png")


if __name__ == "__main__":  # tests/bench/fit_keys.py imports build_rig
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    OUT = args[0] if args else "demo-out"
    main()
