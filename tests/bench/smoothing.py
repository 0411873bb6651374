"""Smoothing captured motion: rotblend's --smooth against Blender's own Butterworth and Gaussian
smoothing (graph.butterworth_smooth, graph.gaussian_smooth: Blender 4.2 and later), on the same
data in the same Blender, in one run. The CMU clip (31 joints, 994 frames at 120 fps) gives the
clean motion, made smooth (scipy's RotationSpline through every 4th frame: the capture's own jitter
and its glitches out, and no filter's own shape in). Noise of a known size (1 and 3 degrees RMS,
white, and white filtered to below 10 Hz) goes on every joint but those whose capture glitches (a
turn of over 30 degrees in one frame: two), keyed as the BVH's Euler channels (ZXY and ZYX) and as
quaternions; each filter then smooths a copy. Measured at every frame, against the clean clip: the
RMS and the worst angle, the RMS at frames near gimbal lock (the middle Euler angle within 15
degrees of 90) and near a wrap (an Euler channel within 15 degrees of +-180), the lag (the time
shift that best matches the clean clip), and the time each takes. Each filter at several settings.
Nothing is asserted (numbers, not a test).

    blender -b --factory-startup --python tests/bench/smoothing.py -- [--quick]
(ROTBLEND_ADDON_DIR: the built add-on, default build/addon.)"""
import argparse
import math
import os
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

rb = native.load()
CLIP = os.path.join(ROOT, "tests", "data", "cmu_131_01.bvh")
CUTOFFS = (4.0, 6.0, 8.0, 10.0)  # Hz
SIGMAS = (1.0, 1.5, 2.0, 3.0)  # frames
NEAR = math.radians(15)
GLITCH = 30.0  # degrees in one frame: a joint of the clip that turns so fast is a glitch of the capture


def joints(ob):
    """[(pose bone, its rotation F-curves in channel order)] of the bones that move."""
    action = ob.animation_data.action
    out = []
    for pb in ob.pose.bones:
        prop = "rotation_quaternion" if pb.rotation_mode == "QUATERNION" else "rotation_euler"
        curves = sorted((fc for fc in channels.of(action) if fc.data_path == f'pose.bones["{pb.name}"].{prop}'),
                        key=lambda fc: fc.array_index)
        if curves:
            out.append((pb, curves))
    return out


def values(curves, frames):
    return np.column_stack([[fc.evaluate(f) for f in frames] for fc in curves])


def as_quats(pb, v):
    if pb.rotation_mode == "QUATERNION":
        return v / np.linalg.norm(v, axis=1, keepdims=True)
    return rb.eulers_to_quats(v, pb.rotation_mode)


def write(pb, curves, q):
    """The rotations q into the bone's keys (one a frame): Euler angles continuous, quaternions
    sign-continuous, as a capture's keys are."""
    if pb.rotation_mode == "QUATERNION":
        q = q * np.where(np.cumsum(np.r_[0, np.einsum("ij,ij->i", q[1:], q[:-1]) < 0]) % 2, -1.0, 1.0)[:, None]
        v = q
    else:
        v = np.unwrap(rb.quats_to_eulers(q, pb.rotation_mode), axis=0)
    for c, fc in enumerate(curves):
        co = np.empty(2 * len(fc.keyframe_points))
        fc.keyframe_points.foreach_get("co", co)
        co[1::2] = v[:, c]
        fc.keyframe_points.foreach_set("co", co)
        fc.update()


def noise(rng, n, deg, band):
    """(n, 3) rotation vectors of `deg` RMS angle: white, or white filtered to below `band` Hz."""
    from scipy.signal import butter, filtfilt
    w = rng.normal(size=(n, 3))
    if band:
        b, a = butter(4, band / 60.0)
        w = filtfilt(b, a, w, axis=0)
    return w * (math.radians(deg) / np.sqrt(np.mean(np.sum(w ** 2, axis=1))))


def smooth_clip(q, frames, every=4):
    """The clip's motion without its own jitter and glitches: scipy's RotationSpline (C2) through
    every 4th frame, at every frame. Neither filter's own: the clean motion each is measured to."""
    from scipy.spatial.transform import Rotation, RotationSpline
    at = np.r_[frames[::every], frames[-1]] if (len(frames) - 1) % every else frames[::every]
    keys = Rotation.from_quat(q[np.searchsorted(frames, at)][:, [1, 2, 3, 0]])
    return RotationSpline(at, keys)(frames).as_quat()[:, [3, 0, 1, 2]]


def graph_editor():
    """A window, area and region of a Graph Editor, for Blender's graph operators."""
    win = bpy.context.window_manager.windows[0]
    area = max(win.screen.areas, key=lambda a: a.width * a.height)
    area.type = "GRAPH_EDITOR"
    area.spaces.active.dopesheet.show_only_selected = False  # every bone's curves, selected or not
    return dict(window=win, area=area, region=next(r for r in area.regions if r.type == "WINDOW"))


def blender_filter(ob, operator, **kw):
    bpy.context.view_layer.objects.active = ob
    ob.select_set(True)
    with bpy.context.temp_override(**graph_editor()):
        bpy.ops.graph.select_all(action="SELECT")
        t = time.perf_counter()
        getattr(bpy.ops.graph, operator)(**kw)
        return time.perf_counter() - t


def rotblend_filter(ob, **kw):
    t = time.perf_counter()
    bake.bake(rb, targets.from_names([ob.name]), BakeOptions(in_place=True, **kw))
    return time.perf_counter() - t


def measure(ob, clean, frames, gimbal, wrap):
    """Angles (degrees) to the clean clip at every frame of every joint measured: RMS, worst, RMS near gimbal
    lock and near a wrap; and the lag, frames."""
    got = {pb.name: as_quats(pb, values(c, frames)) for pb, c in joints(ob) if pb.name in clean}
    a = np.concatenate([np.degrees(rb.rotation_angles(got[n], clean[n])) for n in clean])
    g = np.concatenate([gimbal[n] for n in clean])
    w = np.concatenate([wrap[n] for n in clean])
    shifts = np.arange(-3, 4)
    errs = [np.sqrt(np.mean(np.concatenate([np.degrees(rb.rotation_angles(got[n][max(0, s):len(frames) + min(0, s)],
                                                                          clean[n][max(0, -s):len(frames) - max(0, s)]))
                                            for n in clean]) ** 2)) for s in shifts]
    k = int(np.argmin(errs))
    lag = float(shifts[k])
    if 0 < k < len(shifts) - 1:  # the parabola through the best shift and its neighbours
        e0, e1, e2 = errs[k - 1:k + 2]
        lag += 0.5 * (e0 - e2) / (e0 - 2 * e1 + e2)
    rms = lambda x: float(np.sqrt(np.mean(x ** 2))) if len(x) else float("nan")  # noqa: E731
    return {"rms": rms(a), "worst": float(a.max()), "gimbal": rms(a[g]), "wrap": rms(a[w]), "lag": lag}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="one noise, two cutoffs and sigmas")
    args = ap.parse_args(sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [])
    if bpy.app.version < (4, 2, 0):
        print(f"Blender {bpy.app.version_string}: its Butterworth smoothing came in 4.2; nothing to compare")
        return
    cutoffs, sigmas = (CUTOFFS[1:3], SIGMAS[1:3]) if args.quick else (CUTOFFS, SIGMAS)
    noises = [(1.0, 0), (3.0, 0), (3.0, 10.0)][:1 if args.quick else 3]
    print(f"Blender {bpy.app.version_string}, the CMU clip, 31 joints x 994 frames at 120 fps; "
          "angles to the clean clip, degrees (RMS; worst; RMS near gimbal lock; near a wrap), lag in frames")
    print("| keyed as | noise | filter | setting | RMS | worst | gimbal | wrap | lag | seconds |")
    print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for mode in ("euler", "quaternion"):
        bpy.ops.wm.read_homefile(use_empty=True)
        importers.open_input(CLIP, "QUATERNION" if mode == "quaternion" else None)
        source = next(o for o in bpy.data.objects if o.type == "ARMATURE")
        frames = np.arange(1.0, 995.0)
        clean, gimbal, wrap, glitches = {}, {}, {}, []
        for pb, curves in joints(source):
            q = as_quats(pb, values(curves, frames))
            if np.degrees(rb.rotation_angles(q[1:], q[:-1])).max() > GLITCH:
                glitches.append(pb.name)  # no clean motion to measure against
                continue
            clean[pb.name] = smooth_clip(q, frames)
            e = rb.quats_to_eulers(clean[pb.name], pb.rotation_mode if pb.rotation_mode != "QUATERNION" else "ZXY")
            gimbal[pb.name] = np.abs(np.abs(np.remainder(e[:, 1] + np.pi, 2 * np.pi) - np.pi) - np.pi / 2) < NEAR
            wrap[pb.name] = (np.abs(np.abs(np.remainder(e + np.pi, 2 * np.pi) - np.pi)) > np.pi - NEAR).any(axis=1)
        print(f"({mode}: {len(clean)} joints measured; left out, turning over {GLITCH:g} degrees in a frame: "
              f"{', '.join(glitches) or 'none'})")
        imported = source.animation_data.action
        for deg, band in noises:
            channels.assign(source, imported.copy())  # a key a frame, as imported
            rng = np.random.default_rng(7)
            for pb, curves in joints(source):
                if pb.name not in clean:
                    continue
                q = np.array([rb.quat_mul(c, rb.quat_exp(0.5 * w)) for c, w in
                              zip(clean[pb.name], noise(rng, len(frames), deg, band))])
                write(pb, curves, q)
            noisy = source.animation_data.action.copy()
            label = f"{deg:g} deg {'white' if not band else f'< {band:g} Hz'}"
            row = lambda f, s, m, t: print(  # noqa: E731
                f"| {mode} | {label} | {f} | {s} | {m['rms']:.3f} | {m['worst']:.2f} | {m['gimbal']:.3f} | "
                f"{m['wrap']:.3f} | {m['lag']:+.2f} | {t:.3f} |")
            row("none", "", measure(source, clean, frames, gimbal, wrap), 0.0)
            runs = [("Blender Butterworth", f"{c:g} Hz", "butterworth_smooth",
                     dict(cutoff_frequency=c, filter_order=4, samples_per_frame=1, blend=1.0, blend_in_out=1),
                     dict(smooth=c)) for c in cutoffs]
            # Blender's sigma is a fraction of its width, which cuts it off: at 4 sigma, as rotblend's
            runs += [("Blender Gaussian", f"{s:g} frames", "gaussian_smooth",
                      dict(factor=1.0, sigma=s / round(4 * s), filter_width=round(4 * s)), dict(smooth_sigma=s))
                     for s in sigmas]
            for name, setting, operator, theirs, ours in runs:
                channels.assign(source, noisy.copy())
                t = blender_filter(source, operator, **theirs)
                row(name, setting, measure(source, clean, frames, gimbal, wrap), t)
                channels.assign(source, noisy.copy())
                t = rotblend_filter(source, **ours)
                row("rotblend " + name.split()[1], setting, measure(source, clean, frames, gimbal, wrap), t)


main()
