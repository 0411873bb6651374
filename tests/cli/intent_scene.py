"""Run in Blender: saves the scene of the intent issue's 'Done when' to the .blend given: a two-turn
wheel, a 540-degree prop, stepped keys, a hold between large multi-axis keys, SINE and BACK easing,
hand-set handles, LINEAR multi-axis keys, a quaternion sign flip and a Cycles loop."""
import math
import os
import sys

import bpy
from scipy.spatial.transform import Rotation

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import channels  # noqa: E402
import scenes  # noqa: E402
from scenes import Quaternion, keyed  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_homefile(use_empty=True)


def quats(eulers):
    return [Quaternion(Rotation.from_euler("xyz", e).as_quat()[[3, 0, 1, 2]]) for e in eulers]


keyed("wheel", "XYZ", [(1, (0, 0, 0)), (25, (0, 0, math.radians(720)))], index=2)
keyed("prop", "XYZ", [(1, (0, 0, 0)), (21, (math.radians(540), 0, 0))], index=0)
frames = [1.0, 12.0, 24.0, 33.0, 45.0]
big = quats([(0, 0, 0), (1.6, 0.9, -0.4), (1.6, 0.9, -0.4), (-0.3, 2.2, 1.1), (0.8, 0.1, 2.5)])
scenes.keyed_object("steps", "XYZ", frames, big, interpolation="CONSTANT", location=False)
scenes.keyed_object("hold", "XYZ", frames, big, interpolation="BEZIER", location=False)
one_axis = [(1, (0.5, 0, 0)), (15, (0.5, 2.1, 0)), (30, (0.5, 0.7, 0))]
keyed("sine", "XYZ", one_axis, interpolation="SINE", easing="EASE_IN_OUT", index=1)
keyed("back", "XYZ", one_axis, interpolation="BACK", easing="EASE_OUT", index=1)
handles = keyed("handles", "XYZ", one_axis, index=1)
for kp, dy in zip(channels.of(handles)[0].keyframe_points, (1.5, -0.8, 0.4)):
    kp.handle_left_type = kp.handle_right_type = "FREE"
    kp.handle_right, kp.handle_left = (kp.co.x + 4, kp.co.y + dy), (kp.co.x - 2, kp.co.y - 0.3 * dy)
channels.of(handles)[0].update()
scenes.keyed_object("linear", "QUATERNION", frames, big, interpolation="LINEAR", location=False)
flip = [Quaternion((0, 0, 1), 0.2), -Quaternion((0.3, 0, 1), 1.0), Quaternion((0, 0.2, 1), 1.9)]
scenes.keyed_object("flip", "QUATERNION", [1.0, 11.0, 21.0], flip, interpolation="BEZIER", location=False)
loop = quats([(0, 0, 0), (0.7, 0.3, 0), (0.1, 0.9, 0.5), (-0.5, 0.2, 0.1), (0, 0, 0)])
cycle = scenes.keyed_object("cycle", "XYZ", [1.0, 9.0, 17.0, 25.0, 33.0], loop, interpolation="BEZIER",
                            location=False)
for fc in channels.of(cycle):
    fc.modifiers.new("CYCLES")
bpy.ops.wm.save_as_mainfile(filepath=out)
print("RESULT {}")
