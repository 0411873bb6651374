"""The picture of what a default bake keeps (docs/timing.png, in docs/what-a-bake-keeps.md), run in headless Blender:

    blender -b --factory-startup --python scripts/timing_picture.py -- docs/timing.png

Left, a wheel keyed 0 to 720 degrees with Blender's default BEZIER keys: the bake keeps it as it is
(two turns, Blender's easing). Right, large multi-axis keys with a hold: Blender's angular speed, and
the rebake's with timing 'keys' (Blender's timing on rotblend's path) and 'scheme'."""
import math
import os
import sys

import bpy
import numpy as np
from scipy.spatial.transform import Rotation

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), ".."))
sys.path[:0] = [os.environ.get("ROTBLEND_ADDON_DIR", os.path.join(ROOT, "build", "addon")),
                os.path.join(ROOT, "tests", "blender")]
import rotblend_addon  # noqa: E402
import scenes  # noqa: E402

OUT = sys.argv[sys.argv.index("--") + 1] if "--" in sys.argv else "timing.png"
rotblend_addon.register()


def angles_and_speed(ob, t):
    r = Rotation.from_quat(np.asarray(scenes.playback([ob], t)[0])[:, [1, 2, 3, 0]])
    speed = np.degrees((r[:-1].inv() * r[1:]).magnitude()) / np.diff(t)
    return r, speed


def wheel():
    bpy.ops.wm.read_homefile(use_empty=True)
    ob = bpy.data.objects.new("wheel", None)
    bpy.context.scene.collection.objects.link(ob)
    for f, z in ((1, 0.0), (25, 720.0), (40, 650.0)):
        ob.rotation_euler = (0, 0, math.radians(z))
        ob.keyframe_insert("rotation_euler", index=2, frame=f)
    t = np.arange(1, 40.01, 0.25)
    z = lambda: [math.degrees(v) for v in (ob.animation_data.action.fcurves[0].evaluate(x) for x in t)]  # noqa: E731
    before = z()
    scenes.select_only(ob)
    bpy.ops.rotblend.bake()
    return t, before, z()


def hold(timing):
    bpy.ops.wm.read_homefile(use_empty=True)
    eulers = [(0, 0, 0), (1.6, 0.9, -0.4), (1.6, 0.9, -0.4), (-0.3, 2.2, 1.1), (0.8, 0.1, 2.5)]
    quats = [scenes.Quaternion(Rotation.from_euler("xyz", e).as_quat()[[3, 0, 1, 2]]) for e in eulers]
    frames = [1.0, 12.0, 24.0, 33.0, 45.0]
    ob = scenes.keyed_object("hold", "XYZ", frames, quats, interpolation="BEZIER", location=False)
    t = np.arange(1, 45.01, 0.25)
    _, before = angles_and_speed(ob, t)
    scenes.select_only(ob)
    bpy.ops.rotblend.bake(step=0.25, timing=timing)
    _, after = angles_and_speed(ob, t)
    return t, frames, before, after


import matplotlib  # noqa: E402
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

fig, (a, b) = plt.subplots(1, 2, figsize=(12, 3.6), dpi=100, gridspec_kw={"width_ratios": [2, 3]})
t, before, after = wheel()
a.plot(t, before, color="#d9480f", lw=3, label="Blender")
a.plot(t, after, color="#1864ab", lw=1.2, ls="--", label="rebaked: kept as keyed")
a.set_title("A wheel keyed 0 to 720 degrees (BEZIER)", fontsize=9, loc="left")
a.set_ylabel("Z (degrees)", fontsize=8)
t, frames, blender, keys = hold("keys")
_, _, _, scheme = hold("scheme")
mid = 0.5 * (t[1:] + t[:-1])
b.axvspan(12, 24, color="0.92", zorder=0, label="hold (two equal keys)")
b.plot(mid, blender, color="#d9480f", lw=1.5, label="Blender")
b.plot(mid, keys, color="#1864ab", lw=1.5, label="rebaked, timing 'keys' (default)")
b.plot(mid, scheme, color="#2b8a3e", lw=1.2, ls="--", label="rebaked, timing 'scheme'")
for f in frames:
    b.axvline(f, color="0.75", lw=0.6, zorder=0)
b.set_title("Large multi-axis keys with a hold: angular speed", fontsize=9, loc="left")
b.set_ylabel("degrees / frame", fontsize=8)
for ax in (a, b):
    ax.set_xlabel("frame", fontsize=8)
    ax.tick_params(labelsize=7)
    ax.legend(fontsize=7, loc="upper left")
fig.tight_layout()
fig.savefig(OUT)
print(f"wrote {OUT}")
