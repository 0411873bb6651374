"""Run in a fresh Blender (BLENDER_USER_SCRIPTS pointing at an empty folder): installs the add-on zip
given as the first argument, enables it and runs the operator on a keyed object. Prints RESULT {json}."""
import json
import os
import sys
import traceback

import addon_utils
import bpy

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import bake_with_operator  # noqa: E402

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
    result.update(bake_with_operator.bake())
print("\nRESULT " + json.dumps(result))
