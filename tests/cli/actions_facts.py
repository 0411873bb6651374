"""Run in Blender on a .blend (or with an input file as argument, imported as rotblend imports it):
prints RESULT {json}: per object with animation, its active action, the actions of its NLA strips,
and what it shows at every quarter frame of 1-40 (w x y z), each NLA track soloed in turn (the
importer's tracks are muted; a track plays alone when soloed)."""
import json
import os
import sys

import bpy
import numpy as np

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
if args:
    sys.path.insert(0, os.environ["ROTBLEND_ADDON_DIR"])
    from rotblend_addon.blender import importers  # noqa: E402
    importers.open_input(args[0])
scene = bpy.context.scene
frames = np.arange(1.0, 40.01, 0.25)


def shown(ob):
    out = []
    for f in frames:
        scene.frame_set(int(np.floor(f)), subframe=float(f - np.floor(f)))
        out.append(list(ob.matrix_basis.to_quaternion()))
    return out


facts = {}
for ob in bpy.data.objects:
    ad = ob.animation_data
    if ad is None:
        continue
    strips = {t.name: [s.action.name for s in t.strips if s.action] for t in ad.nla_tracks}
    plays = {}
    active = ad.action
    for t in ad.nla_tracks:  # each track alone, as an animator auditions it
        mute = t.mute
        t.mute, ad.action = False, None
        t.is_solo = True
        plays[t.name] = shown(ob)
        t.is_solo, t.mute, ad.action = False, mute, active
    facts[ob.name] = {"action": active.name if active else None, "strips": strips, "plays": plays}
facts["_actions"] = {a.name: a.use_fake_user for a in bpy.data.actions}
print("\nRESULT " + json.dumps(facts))
