"""Run in Blender on a .blend that `rotblend bake` wrote from intent_scene.py: prints RESULT {json},
per object Blender's playback of the baked action against the original action, computed with scipy
and frame_set (an oracle independent of rotblend), at every quarter frame from 2 frames before the
first key to 2 after the last (and a loop's second period)."""
import json
import os
import sys

import bpy
import numpy as np
from scipy.spatial.transform import Rotation

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
import channels  # noqa: E402
import scenes  # noqa: E402


def playback(ob, action, t):
    channels.assign(ob, action)
    return scenes.playback([ob], t)[0]


facts = {}
for ob in bpy.data.objects:
    baked = ob.animation_data.action
    original = bpy.data.actions[baked.name[:-len(".rotblend")]]
    frames = sorted({kp.co[0] for fc in channels.of(original) for kp in fc.keyframe_points})
    t = np.arange(frames[0] - 2, frames[-1] + 2.001, 0.25)
    before, after = playback(ob, original, t), playback(ob, baked, t)
    f = {"max_deg": float(np.degrees(max(scenes.angle(a, b) for a, b in zip(before, after))))}
    r = Rotation.from_quat(np.asarray(after)[:, [1, 2, 3, 0]])
    steps = (r[:-1].inv() * r[1:]).magnitude()
    if ob.name == "hold":  # frames 12 to 24 hold
        held = (t >= 12) & (t <= 24)
        f["hold_drift_deg"] = float(np.degrees(max(scenes.angle(a, after[np.searchsorted(t, 12)])
                                                   for a in np.asarray(after)[held])))
    if ob.name == "linear":  # constant speed on the great arc, per segment: a quaternion target's is the
        keys = playback(ob, original, frames)  # short way between its keys (scipy's rotation vector)
        kr = Rotation.from_quat(np.asarray(keys)[:, [1, 2, 3, 0]])
        turns = (kr[:-1].inv() * kr[1:]).as_rotvec()
        inside = (t >= frames[0]) & (t <= frames[-1])
        want = scenes.along_turns(keys, turns, t[inside], frames)
        channels.assign(ob, baked)
        f["off_slerp_deg"] = float(np.degrees(max(scenes.angle(a, b) for a, b in zip(np.asarray(after)[inside], want))))
    if ob.name == "flip":  # the angle turned between the first two keys, before and after
        first = (t >= frames[0]) & (t <= frames[1])
        rb = Rotation.from_quat(np.asarray(before)[first][:, [1, 2, 3, 0]])
        f["turned_before_deg"] = float(np.degrees((rb[:-1].inv() * rb[1:]).magnitude().sum()))
        f["turned_after_deg"] = float(np.degrees(steps[first[:-1] & first[1:]].sum()))
        f["short_deg"] = float(np.degrees(scenes.angle(before[np.searchsorted(t, frames[0])],
                                                       before[np.searchsorted(t, frames[1])])))
    if ob.name == "cycle":  # a second period plays the first again; the step across the seam is like the rest
        period = frames[-1] - frames[0]
        one = np.arange(frames[0], frames[-1] + 0.001, 0.25)
        channels.assign(ob, baked)
        a, b = scenes.playback([ob], one)[0], scenes.playback([ob], one + period)[0]
        f["second_period_deg"] = float(np.degrees(max(scenes.angle(x, y) for x, y in zip(a, b))))
        around = scenes.playback([ob], frames[-1] + np.arange(-1, 1.001, 0.25))[0]
        seam = [scenes.angle(x, y) for x, y in zip(around[:-1], around[1:])]
        f["seam_step_ratio"] = float(max(seam) / min(seam))
        f["modifiers"] = sorted({m.type for fc in channels.of(baked) for m in fc.modifiers})
    facts[ob.name] = f
print("RESULT " + json.dumps(facts))
