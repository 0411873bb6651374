"""Smoothness at every instant, in one run of headless Blender: per scene, Blender's own playback
against the default rebake (the sharpest corner at a key, the largest acceleration inside a segment,
both measured 1/16 frame apart where the bake writes), how many keys and segments the rebake plays
rougher than Blender where it changes it, and how far Blender's playback of the keys a bake writes
strays from the rebake between its samples: LINEAR keys at every sample (what a bake wrote before),
BEZIER keys at every sample with the curve's own slopes, and the keys the bake writes (those, and keys
between where a sample interval turns too fast), with the keys each writes. Nothing is asserted
(numbers, not a test); docs/smoothness.md holds a run.

    blender -b --factory-startup --python tests/bench/smoothness.py -- [--timing keys|scheme]
(scripts/bench.sh runs it.)"""
import argparse
import math
import os
import sys

import bpy
import numpy as np

ROOT = os.path.abspath(os.path.join(os.path.dirname(__file__), "..", ".."))
sys.path.insert(0, os.environ.get("ROTBLEND_ADDON_DIR", os.path.join(ROOT, "build", "addon")))
sys.path.insert(0, os.path.join(ROOT, "tests", "blender"))
from rotblend_addon import native  # noqa: E402
from rotblend_addon.blender import bake, compare, fit, importers, output, plan, rebake, targets, write  # noqa: E402
from rotblend_addon.core import segments  # noqa: E402
from rotblend_addon.core.options import BakeOptions  # noqa: E402
import scenes  # noqa: E402

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from fit_keys import demo_rig  # noqa: E402  the benchmarks' scenes

rb = native.load()
DATA = os.path.join(ROOT, "tests", "data")


def large_keys():
    frames, quats = scenes.key_rotations()
    for mode in ("QUATERNION", "XYZ"):
        scenes.keyed_object("large_" + mode, mode, frames, quats, "BEZIER", location=False)


SCENES = [("demo rig (4 bones)", demo_rig, {}),
          ("hand-keyed, 5 objects", scenes.hand_keyed_scene, {}),
          ("keys 90-160 degrees apart", large_keys, {}),
          ("Fox: Survey, Walk, Run", lambda: importers.open_input(os.path.join(DATA, "Fox.glb"), None),
           {"all_actions": True}),
          ("CMU clip, every 8th key", lambda: (importers.open_input(os.path.join(DATA, "cmu_131_01.bvh"), None),
                                              importers.rekey_rotations(8)), {})]


def played(plan, output, fine, samples, values, held, pieces, tolerance):
    """rotblend.hermite_keys over a plan's written samples with these pieces: (keys per channel, worst
    angle in degrees)."""
    corners = np.isin(samples, plan.key_frames) | held
    corners[1:] |= held[:-1]  # the jump after a hold
    r = rb.hermite_keys(samples, values, output.mode, ~fine | held | corners, corners, pieces, tolerance,
                        min_gap=0.0125)
    written = np.zeros(len(samples), bool)  # keys with a written piece on a side
    written[:-1] |= pieces != write.Piece.NONE
    written[1:] |= pieces != write.Piece.NONE
    return int(written[r["at"]].sum()), math.degrees(r["max_angle"])


def row(name, build, extra, timing):
    bpy.ops.wm.read_homefile(use_empty=True)
    build()
    options = BakeOptions(timing=timing, **extra)
    chosen = targets.from_names()
    report = compare.compare(rb, chosen, options)
    c = [t["compare"] for t in report["targets"]]
    worst = lambda k: max((x[k] or 0.0) for x in c)  # noqa: E731
    rougher = sum(len(x["rougher_corners_at"]) + len(x["rougher_acceleration_at"]) for x in c)
    plans = plan.prepare(rb, chosen, options, {"skipped": [], "actions": {}})
    rebaked = rebake.resample(rb, plans, options)
    linear = [0, 0.0]
    hermite = [0, 0.0]
    for p, q in zip(plans, rebaked):
        out = output.output_of(rb, p, q, options)
        a, b = p.span
        if not (out.modes[a:b] == write.SAMPLES).any():
            continue
        samples, values, held, fine = fit.written_samples(p, out)
        lin = ((p.kinds == segments.LINE) & ~p.as_blender)[a:b]
        pieces = write.pieces_of(samples, p.key_frames[a:b + 1], out.modes[a:b], np.ones_like(lin), held)
        cubic = np.where(pieces == write.Piece.LINEAR, write.Piece.CUBIC, pieces)
        for acc, kind in ((linear, pieces), (hermite, cubic)):
            n, angle = played(p, out, fine, samples, values, held, kind, 1.0)
            acc[0] += n * values.shape[1]
            acc[1] = max(acc[1], angle)
    baked = bake.bake(rb, chosen, options)
    played_deg = baked["totals"].get("subframe", {}).get("max_angle_deg", 0.0)
    return (f"| {name} | {worst('max_corner_blender'):.3f} / {worst('max_corner_rebaked'):.3f} | "
            f"{worst('max_acceleration_blender'):.2f} / {worst('max_acceleration_rebaked'):.2f} | {rougher} | "
            f"{linear[1]:.3g} ({linear[0]:,}) | {hermite[1]:.3g} ({hermite[0]:,}) | "
            f"{played_deg:.3g} ({baked['totals']['keys_written']:,}) |")


def main():
    args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else []
    ap = argparse.ArgumentParser()
    ap.add_argument("--timing", default="keys")
    a = ap.parse_args(args)
    print(f"Blender {bpy.app.version_string}, timing '{a.timing}', step 1; angles in degrees, corners in degrees per "
          "frame, accelerations in degrees per frame^2; (keys written)")
    print("| scene | corner: Blender / rebake | acceleration: Blender / rebake | rougher | LINEAR keys every sample "
          "| BEZIER keys every sample | the bake's keys |")
    print("| --- | --- | --- | --- | --- | --- | --- |")
    for name, build, extra in SCENES:
        print(row(name, build, extra, a.timing), flush=True)


main()
