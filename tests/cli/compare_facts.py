"""Run in Blender after `rotblend compare ... --method geodesic --scheme linear`: loads the same input
the same way and recomputes the report's numbers with mathutils and the F-curves themselves (an oracle
independent of rotblend's math). Args: INPUT REPORT.json [BVH_ROTATE_MODE or -] [REKEY or 0]."""
import json
import os
import sys

import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1:]
sys.path.insert(0, os.environ["ROTBLEND_ADDON_DIR"])
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "blender"))
from rotblend_addon.blender import importers  # noqa: E402  loading only: the same scene as the command saw
import channels  # noqa: E402
from scenes import angle  # noqa: E402  rotation angle in radians, q ~ -q

path, report_path, rotate_mode, rekey = args[0], args[1], args[2], int(args[3])
importers.open_input(path, None if rotate_mode == "-" else rotate_mode)
if rekey:
    importers.rekey_rotations(rekey)
report = json.load(open(report_path))
scene = bpy.context.scene


def shown(pb, f):
    scene.frame_set(int(np.floor(f)), subframe=float(f - np.floor(f)))
    return pb.matrix_basis.to_quaternion()


out = []
for t in report["targets"]:
    ob = bpy.data.objects[t["object"]]
    pb = ob.pose.bones[t["bone"]]
    action = bpy.data.actions[t["action"]]  # the importer's others are in NLA tracks
    channels.assign(ob, action)
    fcs = [channels.of(action).find(pb.path_from_id("rotation_quaternion"), index=i) for i in range(4)]
    keys = np.array(t["series"]["key_frames"])
    raw_keys = np.array([[fc.evaluate(k) for fc in fcs] for k in keys])
    long_way = int(np.sum(np.sum(raw_keys[1:] * raw_keys[:-1], axis=1) < 0))
    frames = np.array(t["series"]["frames"])
    min_norm = float(min(np.linalg.norm([fc.evaluate(f) for fc in fcs]) for f in frames))
    f = t["compare"]["frame_of_max_deviation"]
    i = min(int(np.searchsorted(keys, f, side="right")) - 1, len(keys) - 2)
    u = (f - keys[i]) / (keys[i + 1] - keys[i])
    slerp = shown(pb, keys[i]).slerp(shown(pb, keys[i + 1]), u)  # geodesic/linear, by mathutils
    out.append({"target": t["target"], "long_way": long_way, "min_norm": min_norm,
                "deviation_at_max": float(np.degrees(angle(shown(pb, f), slerp)))})
print("\nRESULT " + json.dumps(out))
