"""Run by PyPI's bpy (scripts/official.sh), BLENDER_USER_RESOURCES pointing at an empty folder:
installs the extension zip given as the argument with Blender's own extension machinery, enabled
on install, then bakes a keyed object with the operator. Exits 1, saying why, where any step fails."""
import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "cli"))
import bake_with_operator  # noqa: E402

zip_path = sys.argv[1]
user = os.environ["BLENDER_USER_RESOURCES"]
result = bpy.ops.extensions.package_install_files(filepath=zip_path, repo="user_default", enable_on_install=True)
name = "bl_ext.user_default.rotblend"
problems = []
if result != {"FINISHED"} or name not in bpy.context.preferences.addons:
    problems.append(f"the extension did not install and enable ({result})")
else:
    installed = sys.modules[name].__file__
    if not installed.startswith(user):
        problems.append(f"enabled from {installed}, not from the fresh user folder {user}")
    native = sys.modules[name + ".native"].load()
    core = native._core.__file__
    if not core.startswith(user):
        problems.append(f"the compiled module came from {core}, not from the extension")
    r = bake_with_operator.bake()
    if r != {"bake": ["FINISHED"], "action": "obAction.rotblend", "keys": 21}:
        problems.append(f"the bake gave {r}")
    else:
        print(f"rotblend official: {bpy.app.version_string}: the extension installed into {user}, "
              f"loaded {os.path.basename(core)} and baked {r['keys']} keys")
for p in problems:
    print("rotblend official: " + p, file=sys.stderr)
sys.exit(1 if problems else 0)
