"""Editable bakes, in one run of headless Blender: the keys a bake with a tolerance writes, against the
source keys and against a key every frame, and Blender's own playback of them against the rebake
(read back with fcurve.evaluate at every frame), in keys and in key frames (a rotation's channels
keyed at one frame count once), on the demo rig, a hand-keyed scene (keys 10 to 30 frames apart,
large angles) and the CMU clip imported as quaternions; then the native fit's time per
million samples, the median of several runs. Nothing is asserted (numbers, not a test).

    blender -b --factory-startup --python tests/bench/fit_keys.py -- [--repeat N]
(scripts/bench.sh runs it; tests/gui/decimate.py sets Blender's own Decimate beside it.)"""
import argparse
import importlib.util
import math
import os
import statistics
import sys
import time

import bpy
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.environ.get("ROTBLEND_ADDON_DIR", os.path.join(ROOT, "build", "addon")))
from rotblend_addon import native  # noqa: E402
from rotblend_addon.blender import bake, importers, targets  # noqa: E402
from rotblend_addon.core.options import BakeOptions  # noqa: E402

sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
import channels  # noqa: E402  F-curves in every Blender's API
import scenes  # noqa: E402

rb = native.load()


def demo_rig():
    spec = importlib.util.spec_from_file_location("demo", os.path.join(ROOT, "scripts", "demo.py"))
    demo = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(demo)
    demo.build_rig()


def hand_keyed():
    bpy.ops.wm.read_homefile(use_empty=True)
    scenes.hand_keyed_scene()


def cmu():
    bpy.ops.wm.read_homefile(use_empty=True)
    importers.open_input(os.path.join(ROOT, "tests", "data", "cmu_131_01.bvh"), "QUATERNION")


def rotation_keys():
    """(keys, key frames): the rotation channels' keys, and the frames keyed per rotation (its channels'
    frames together: one per target and frame)."""
    keys, frames = 0, 0
    for ob in bpy.data.objects:
        if ob.animation_data and ob.animation_data.action:
            keys += sum(len(fc.keyframe_points) for fc in channels.of(ob) if "rotation" in fc.data_path)
            frames += sum(map(len, channels.rotation_key_frames(ob).values()))
    return keys, frames


def row(name, build, tolerance):
    build()
    source, source_frames = rotation_keys()
    report = bake.bake(rb, targets.from_names(), BakeOptions(tolerance=tolerance))
    fit = report["totals"]["fit"]
    frames = rotation_keys()[1]
    print(f"{name:18} {source:>8,} {fit['keys_every_step']:>10,} {fit['keys']:>8,} {tolerance:>6g} "
          f"{fit['max_angle_deg']:>8.4f} {fit['keys'] / source:>8.2f} {fit['keys_every_step'] / fit['keys']:>8.1f} "
          f"{source_frames:>8,} {frames:>8,} {frames / source_frames:>8.2f}")


def fit_time(repeat):
    """Seconds per million samples for rotblend.fit_keys on a smooth quaternion curve with noise."""
    t = np.arange(200_000, dtype=float)
    rng = np.random.default_rng(0)
    angles = np.stack([np.sin(t / 37) * 0.9, np.cos(t / 53) * 0.6, np.sin(t / 29 + 1) * 0.4], 1)
    angles += rng.normal(0, 2e-4, angles.shape)
    q = rb.eulers_to_quats(angles, "XYZ")
    times = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        r = rb.fit_keys(t, q, "QUATERNION", None, math.radians(0.1))
        times.append(time.perf_counter() - t0)
    return statistics.median(times) / len(t) * 1e6, len(t) / len(r["at"])


def main():
    argv = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    p = argparse.ArgumentParser(prog="fit_keys.py")
    p.add_argument("--repeat", type=int, default=5)
    args = p.parse_args(argv)
    print(f"{'scene':18} {'source':>8} {'per frame':>10} {'fitted':>8} {'tol':>6} {'measured':>8} "
          f"{'x source':>8} {'1/x frame':>8} {'source':>8} {'fitted':>8} {'x source':>8}")
    print(f"{'':18} {'(keys)':>8} {'(keys)':>10} {'(keys)':>8} {'(deg)':>6} {'(deg)':>8} {'':>8} {'':>8} "
          f"{'(frames)':>8} {'(frames)':>8}")
    row("demo rig", demo_rig, 0.05)
    row("hand-keyed scene", hand_keyed, 0.05)
    for tolerance in (0.05, 0.1, 0.2):
        row("CMU (quaternions)", cmu, tolerance)
    per_million, ratio = fit_time(args.repeat)
    print(f"fit_keys: {per_million:.3f} s per million samples (median of {args.repeat}; 4 channels, "
          f"one key per {ratio:.1f} samples at 0.1 degrees)")


if __name__ == "__main__":  # tests/gui/decimate.py imports the scenes
    main()
