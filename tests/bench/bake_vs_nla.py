"""Bake speed, in one run of headless Blender: rotblend's bake against Blender's own bpy.ops.nla.bake on
the CMU clip (31 bones, 994 frames), and rotblend on a synthetic 100-bone rig at 2,500 / 5,000 / 10,000 /
20,000 frames to show that its time grows linearly. Medians; nothing is asserted (speed is not a test).

    blender -b --factory-startup --python tests/bench/bake_vs_nla.py -- [--repeat N] [--nla-repeat N]
(scripts/bench.sh runs it with the add-on built in build/addon.)"""
import argparse
import os
import statistics
import sys
import tempfile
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

rb = native.load()


def median_time(setup, run, repeat):
    """(the median time of `repeat` runs, each after setup(), the last run's result)."""
    times, results = median_times(setup, run, repeat)
    return statistics.median(times), results[-1]


def median_times(setup, run, repeat):
    times, results = [], []
    for _ in range(repeat):
        setup()
        t = time.perf_counter()
        results.append(run())
        times.append(time.perf_counter() - t)
    return times, results


def phases(reports):
    """Where rotblend's time went (the reports' phase_seconds), the median of each phase, as a line."""
    names = reports[0]["totals"]["phase_seconds"]
    return ", ".join(f"{n} {statistics.median(r['totals']['phase_seconds'][n] for r in reports) * 1e3:.0f} ms"
                     for n in names)


def cmu_file(tmp):
    path = os.path.join(tmp, "cmu.blend")
    bpy.ops.wm.read_homefile(use_empty=True)
    importers.open_input(os.path.join(ROOT, "tests", "data", "cmu_131_01.bvh"))
    bpy.ops.wm.save_as_mainfile(filepath=path)
    return path


def rotblend_bake(step=1.0):
    return bake.bake(rb, targets.from_names(), BakeOptions(step=step, max_samples=10**8))


def nla_bake():
    ob = next(o for o in bpy.context.scene.objects if o.pose)
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    bpy.ops.object.mode_set(mode="POSE")
    bpy.ops.pose.select_all(action="SELECT")
    start, end = bpy.context.scene.frame_start, bpy.context.scene.frame_end
    bpy.ops.nla.bake(frame_start=start, frame_end=end, only_selected=True, bake_types={"POSE"})
    return sum(len(fc.keyframe_points) for fc in channels.of(ob))


def synthetic(frames, bones=100, key_every=10):
    """bones quaternion bones keyed every key_every frames over `frames` frames (keys written in bulk)."""
    bpy.ops.wm.read_homefile(use_empty=True)
    arm = bpy.data.armatures.new("rig")
    ob = bpy.data.objects.new("rig", arm)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.mode_set(mode="EDIT")
    for n in range(bones):
        b = arm.edit_bones.new(f"b{n}")
        b.head, b.tail = (n, 0, 0), (n, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    action = channels.new_action("synthetic")
    channels.assign(ob, action)
    rng = np.random.default_rng(0)
    key_frames = np.arange(1, frames + 1, key_every, dtype=float)
    for n in range(bones):
        pb = ob.pose.bones[n]
        pb.rotation_mode = "QUATERNION"
        rv = np.cumsum(rng.normal(0, 0.4, (len(key_frames), 3)), axis=0)
        q = rb.eulers_to_quats(rv, "XYZ")  # any smooth-ish path of rotations
        for c in range(4):
            fc = channels.of(action).new(pb.path_from_id("rotation_quaternion"), index=c, action_group=pb.name)
            fc.keyframe_points.add(len(key_frames))
            co = np.empty(2 * len(key_frames))
            co[0::2], co[1::2] = key_frames, q[:, c]
            fc.keyframe_points.foreach_set("co", co)
            fc.update()
    return ob


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=5)
    ap.add_argument("--nla-repeat", type=int, default=1, help="nla.bake takes ~40 s a run here")
    a = ap.parse_args(args)
    with tempfile.TemporaryDirectory() as tmp:
        path = cmu_file(tmp)
        load = lambda: bpy.ops.wm.open_mainfile(filepath=path)  # noqa: E731
        times, reports = median_times(load, rotblend_bake, a.repeat)
        t_ours, keys_ours = statistics.median(times), reports[-1]["totals"]["keys_written"]
        halves, halved = median_times(load, lambda: rotblend_bake(0.5), a.repeat)
        t_nla, keys_nla = median_time(load, nla_bake, a.nla_repeat)
    print(f"CMU 131_01 (31 bones, 994 frames), median of {a.repeat} / {a.nla_repeat} runs:")
    print(f"  rotblend bake   {t_ours * 1e3:9.1f} ms  {keys_ours:9,} rotation keys (a key every frame: nothing "
          "to bake between them)")
    print(f"    where its time goes (medians): {phases(reports)}")
    t_half, keys_half = statistics.median(halves), halved[-1]["totals"]["keys_written"]
    print(f"  ... step 0.5    {t_half * 1e3:9.1f} ms  {keys_half:9,} rotation keys (each frame baked between its keys, "
          f"checked every 1/16 frame)")
    print(f"    where its time goes (medians): {phases(halved)}")
    print(f"  bpy.ops.nla.bake {t_nla * 1e3:8.1f} ms  {keys_nla:9,} keys (location, rotation and scale: 3.4 has no "
          "channel filter)")
    print(f"  ratio: {t_nla / t_ours:.0f}x faster; at step 0.5 {t_nla / t_half:.0f}x, per key written "
          f"{(t_nla / keys_nla) / (t_half / keys_half):.0f}x")
    print(f"synthetic rig, 100 quaternion bones keyed every 10 frames, median of {a.repeat} runs:")
    base = None
    for frames in (2500, 5000, 10000, 20000):
        t, report = median_time(lambda: synthetic(frames), rotblend_bake, a.repeat)
        keys = report["totals"]["keys_written"]
        per_frame = t / frames
        base = base or per_frame
        print(f"  {frames:6} frames  {t * 1e3:8.1f} ms  {keys:10,} keys  {keys / t / 1e6:5.2f} M keys/s  "
              f"time per frame x{per_frame / base:.2f} of the 2,500-frame run")


if __name__ == "__main__":
    main()
