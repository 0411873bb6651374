"""PyPI's bpy standing in for the `blender` executable, so that the command line's tests (tests/cli)
run on official builds: `python blender.py [-b] [--factory-startup] [FILE.blend] [--python-exit-code N]
(--python FILE | --python-expr EXPR) [-- ARGS]` and `--version`, as Blender reads them. Blender's
own sub-commands (`-c extension ...`) are not a module's: those exit 2, saying so
(tests/official/install_and_bake.py installs the extension instead)."""
import runpy
import sys
import traceback

import bpy

args = sys.argv[1:]
if "--version" in args:
    print(f"Blender {bpy.app.version_string}")
    sys.exit(0)
ours = args[:args.index("--")] if "--" in args else args
exit_code, script, expr, blend = 0, None, None, None
i = 0
while i < len(ours):
    a = ours[i]
    if a in ("-b", "--background", "--factory-startup"):
        pass
    elif a == "--python-exit-code":
        exit_code, i = int(ours[i + 1]), i + 1
    elif a == "--python":
        script, i = ours[i + 1], i + 1
    elif a == "--python-expr":
        expr, i = ours[i + 1], i + 1
    elif a.endswith(".blend"):
        blend = a
    else:
        print(f"blender.py: '{a}' is Blender's, not the bpy module's", file=sys.stderr)
        sys.exit(2)
    i += 1
if blend:
    bpy.ops.wm.open_mainfile(filepath=blend)
sys.argv = ["blender"] + args  # what a script in Blender finds there
try:
    if script:
        runpy.run_path(script, run_name="__main__")
    elif expr:
        exec(compile(expr, "<string>", "exec"), {"__name__": "__main__"})
except SystemExit:
    raise
except BaseException:
    traceback.print_exc()
    sys.exit(exit_code)
sys.exit(0)
