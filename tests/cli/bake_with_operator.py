"""The operator as an animator runs it once rotblend is installed: a keyed object baked with
bpy.ops.rotblend.bake(). Imported by install_and_bake.py; run by itself (in a Blender whose user
preferences have the rotblend extension enabled), prints RESULT {json} with the module that loaded."""
import json
import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import channels  # noqa: E402  F-curves in every Blender's API


def bake():
    """Keys an object with LINEAR quaternion keys (baked as slerp: a key on every frame), bakes it."""
    bpy.ops.wm.read_homefile(use_empty=True)
    ob = bpy.data.objects.new("ob", None)
    bpy.context.scene.collection.objects.link(ob)
    ob.rotation_mode = "QUATERNION"
    for f, q in ((1, (1, 0, 0, 0)), (11, (0, 0, 0, 1)), (21, (0, 1, 0, 0))):
        ob.rotation_quaternion = q
        ob.keyframe_insert("rotation_quaternion", frame=f)
    for fc in channels.of(ob):
        for kp in fc.keyframe_points:
            kp.interpolation = "LINEAR"
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    return {"bake": sorted(bpy.ops.rotblend.bake()), "action": ob.animation_data.action.name,
            "keys": len(channels.of(ob)[0].keyframe_points)}


if __name__ == "__main__":
    result = bake()
    native = [m for name, m in sys.modules.items() if name.endswith(".native") and "rotblend" in name]
    module = native[0].load() if native else None
    result["module"] = module.__name__ if module else None
    result["module_file"] = getattr(getattr(module, "_core", None), "__file__", None)  # the compiled one
    print("\nRESULT " + json.dumps(result))
