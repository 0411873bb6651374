"""Run in Blender: saves to the .blend given a scene whose targets a bake takes one by one: `good`
(multi-axis keys, rebaked), `driven` (a driver on a rotation channel: refused), `one` (a single key:
a hold, kept), `linear` (multi-axis keys extrapolated linearly beyond them), `a,b` (a comma in its
name), `follower` (no keys: a Copy Rotation constraint turns it after `good`) and `stripped` (its
action only in an NLA strip, no active action)."""
import math
import os
import sys

import bpy

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import channels  # noqa: E402
import scenes  # noqa: E402

out = sys.argv[sys.argv.index("--") + 1]
bpy.ops.wm.read_homefile(use_empty=True)
d = math.radians
multi = [(1, (0.0, 0.0, 0.0)), (10, (d(70), d(40), d(-20))), (20, (d(10), d(110), d(60))),
         (30, (d(-50), d(30), d(150)))]
scenes.keyed("good", "XYZ", multi)
driven = scenes.keyed("driven", "XYZ", multi)
channels.of(driven).remove(channels.of(driven).find("rotation_euler", index=2))
driven.driver_add("rotation_euler", 2)
scenes.keyed("one", "XYZ", [(5, (0.1, 0.2, 0.3))])
for fc in channels.of(scenes.keyed("linear", "XYZ", multi)):
    fc.extrapolation = "LINEAR"
scenes.keyed("a,b", "XYZ", multi)
follower = bpy.data.objects.new("follower", None)
bpy.context.scene.collection.objects.link(follower)
follower.constraints.new("COPY_ROTATION").target = bpy.data.objects["good"]
stripped = scenes.keyed("stripped", "XYZ", multi)
action = stripped.animation_data.action
stripped.animation_data.nla_tracks.new().strips.new("walk", 1, action)
stripped.animation_data.action = None
bpy.ops.wm.save_as_mainfile(filepath=out, compress=False)  # 5.x compresses by default: the tests read its header
print("RESULT {}")
