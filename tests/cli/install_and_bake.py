"""Run in a fresh Blender (BLENDER_USER_SCRIPTS pointing at an empty folder): installs the add-on zip
given as the first argument, enables it and runs the operator on a keyed object. Prints RESULT {json}."""
import json
import sys
import traceback

import addon_utils
import bpy

zip_path = sys.argv[sys.argv.index("--") + 1]
result = {}
bpy.ops.preferences.addon_install(filepath=zip_path, overwrite=True)
result["installed_in"] = [m.__file__ for m in addon_utils.modules(refresh=True) if m.__name__ == "rotblend_addon"]
try:
    bpy.ops.preferences.addon_enable(module="rotblend_addon")
except Exception:
    result["enable_error"] = traceback.format_exc()
result["enabled"] = "rotblend_addon" in bpy.context.preferences.addons
if result["enabled"]:
    bpy.ops.wm.read_homefile(use_empty=True)
    ob = bpy.data.objects.new("ob", None)
    bpy.context.scene.collection.objects.link(ob)
    ob.rotation_mode = "QUATERNION"
    for f, q in ((1, (1, 0, 0, 0)), (11, (0, 0, 0, 1)), (21, (0, 1, 0, 0))):
        ob.rotation_quaternion = q
        ob.keyframe_insert("rotation_quaternion", frame=f)
    for fc in ob.animation_data.action.fcurves:  # LINEAR keys: baked as slerp, a key on every frame
        for kp in fc.keyframe_points:
            kp.interpolation = "LINEAR"
    ob.select_set(True)
    bpy.context.view_layer.objects.active = ob
    result["bake"] = sorted(bpy.ops.rotblend.bake())
    result["action"] = ob.animation_data.action.name
    result["keys"] = len(ob.animation_data.action.fcurves[0].keyframe_points)
print("\nRESULT " + json.dumps(result))
