"""Run in Blender on a .blend: prints RESULT {json}: per object, the rotation Blender shows (w x y z,
matrix_basis) every 1/16 frame over the frames given (first, last)."""
import json
import math
import sys

import bpy

first, last = map(float, sys.argv[sys.argv.index("--") + 1:][:2])
frames = [first + n / 16 for n in range(int((last - first) * 16) + 1)]
out = {ob.name: [] for ob in bpy.data.objects}
for f in frames:
    whole = math.floor(f)
    bpy.context.scene.frame_set(int(whole), subframe=f - whole)
    for ob in bpy.data.objects:
        out[ob.name].append(list(ob.matrix_basis.to_quaternion()))
print("RESULT " + json.dumps({"frames": frames, "objects": out}))
