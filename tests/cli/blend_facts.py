"""Run in Blender on a baked .blend: prints RESULT {json} with what the tests check, computed with
mathutils (an oracle independent of rotblend): per target the rotation the original action shows at
each of its key frames, against the baked one."""
import json
import os
import sys

import bpy
import numpy as np

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import channels  # noqa: E402
from scenes import angle  # noqa: E402  rotation angle in radians, q ~ -q

args = sys.argv[sys.argv.index("--") + 1:]
max_frames = int(args[0]) if args else 100


def shown(holder):
    return np.array(tuple(holder.matrix_basis.to_quaternion()), float)


facts = {"actions": {a.name: {"fake_user": a.use_fake_user, "users": a.users, "fcurves": len(channels.of(a))}
                     for a in bpy.data.actions}, "objects": {}}
scene = bpy.context.scene
for ob in bpy.data.objects:
    ad = ob.animation_data
    if not ad or not ad.action or not ob.pose:
        continue
    baked = ad.action
    original = bpy.data.actions.get(baked.name[:-len(".rotblend")]) if baked.name.endswith(".rotblend") else None
    keyed = original or baked  # the original's key frames: between them a bake may change the motion
    frames = sorted({kp.co[0] for fc in channels.of(keyed) if "rotation" in fc.data_path for kp in fc.keyframe_points})
    frames = frames[:max_frames]
    worst, steps, sign_flips = {}, {}, 0
    for which, action in (("baked", baked), ("original", original)):
        if action is None:
            continue
        ad.action = action
        per_bone = {b.name: [] for b in ob.pose.bones}
        for f in frames:
            scene.frame_set(int(f), subframe=f - int(f))
            for b in ob.pose.bones:
                per_bone[b.name].append(shown(b))
        steps[which] = per_bone
    ad.action = baked
    for name, qs in steps["baked"].items():
        if "original" in steps:
            worst[name] = max(angle(a, b) for a, b in zip(qs, steps["original"][name]))
    flips = {}  # per action and bone: sign flips of the raw quaternion channels between keys
    for which, action in (("baked", baked), ("original", original)):
        for b in (ob.pose.bones if action else []):
            fcs = [channels.of(action).find(b.path_from_id("rotation_quaternion"), index=i) for i in range(4)]
            if all(fcs):
                q = np.array([[kp.co[1] for kp in fc.keyframe_points] for fc in fcs]).T
                flips.setdefault(which, {})[b.name] = int(np.sum(np.sum(q[1:] * q[:-1], axis=1) < 0))
    facts["objects"][ob.name] = {"action": baked.name, "original": original.name if original else None,
                                 "frames": len(frames), "worst_angle_to_original": worst,
                                 "modes": {b.name: b.rotation_mode for b in ob.pose.bones},
                                 "raw_quaternion_sign_flips": flips}
print("\nRESULT " + json.dumps(facts))
