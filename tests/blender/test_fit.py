"""Editable bakes (--tolerance): rotblend's model of Blender's F-curve evaluation against Blender's own
fcurve.evaluate, and a bake with a tolerance against Blender's own playback (frame_set, then the
matrix) of the same bake with a key on every step: within the tolerance at every step and source key,
source keys kept, holds and steps exact, fewer keys."""
import math
import os

import bpy
import numpy as np
import pytest
from mathutils import Euler, Quaternion

import channels
import scenes
from rotblend_addon.blender import bake, importers, plan, rebake, targets
from rotblend_addon.core.options import BakeOptions

DATA = os.path.join(os.path.dirname(__file__), "..", "data")


def random_curve(rng, action, extrapolation):
    """An F-curve of up to 8 keys, CONSTANT, LINEAR or BEZIER, with FREE handles that reach anywhere on
    their side (past the neighbouring key too: Blender shortens those)."""
    fc = channels.of(action).new("location", index=0)
    x = np.unique(np.round(rng.uniform(-20, 40, int(rng.integers(1, 9))), 2))
    n = len(x)
    co = np.stack([x, rng.normal(0, 3, n)], 1)
    fc.keyframe_points.add(n)
    fc.keyframe_points.foreach_set("co", co.ravel())
    fc.keyframe_points.foreach_set("interpolation", rng.choice([0, 1, 2, 2, 2], n).astype(np.int32))
    for kp in fc.keyframe_points:
        kp.handle_left_type = kp.handle_right_type = "FREE"
    left = co + np.stack([-rng.exponential(4, n), rng.normal(0, 5, n)], 1)
    right = co + np.stack([rng.exponential(4, n), rng.normal(0, 5, n)], 1)
    fc.keyframe_points.foreach_set("handle_left", left.ravel())
    fc.keyframe_points.foreach_set("handle_right", right.ravel())
    fc.extrapolation = extrapolation
    fc.update()
    return fc


def keys_of(fc):
    n = len(fc.keyframe_points)
    out = {}
    for name in ("co", "handle_left", "handle_right"):
        a = np.empty(2 * n)
        fc.keyframe_points.foreach_get(name, a)
        out[name] = a.reshape(n, 2)
    out["interpolation"] = np.empty(n, np.int32)
    fc.keyframe_points.foreach_get("interpolation", out["interpolation"])
    return out


def test_bezier_model_is_blenders_evaluation(native):
    rng = np.random.default_rng(11)
    action = channels.new_action("curves")
    worst, compared = 0.0, 0
    for trial in range(200):
        extrapolation = ("CONSTANT", "LINEAR")[trial % 2]
        fc = random_curve(rng, action, extrapolation)
        k = keys_of(fc)
        x = k["co"][:, 0]
        frames = np.concatenate([rng.uniform(x[0] - 5, x[-1] + 5, 300), x, x + 3e-5, x - 2e-4])
        ours = native.evaluate_fcurve(k["co"], k["handle_left"], k["handle_right"], k["interpolation"], frames,
                                      extrapolation)
        theirs = np.array([fc.evaluate(f) for f in frames])
        worst = max(worst, float(np.abs(ours - theirs).max()))
        compared += len(frames)
        channels.of(action).remove(fc)
    assert compared > 60000
    assert worst <= 1e-9, worst


def test_bezier_model_refuses_what_it_does_not_model(native):
    co = np.array([[1.0, 0.0], [5.0, 1.0]])
    with pytest.raises(ValueError, match=r"interpolation\[0\] = 3: only CONSTANT"):
        native.evaluate_fcurve(co, co, co, [3, 2], [2.0])
    with pytest.raises(ValueError, match="extrapolation"):
        native.evaluate_fcurve(co, co, co, [2, 2], [2.0], "CYCLIC")
    with pytest.raises(ValueError, match="sorted"):
        native.evaluate_fcurve(co[::-1].copy(), co[::-1].copy(), co[::-1].copy(), [2, 2], [2.0])


def test_read_evaluates_modelled_curves_natively_and_others_in_blender(native):
    """read.values_at: F-curves of CONSTANT, LINEAR and BEZIER keys are read in bulk and played by the
    native model (handles crossing their keys too); one with an easing key, one with a modifier, one
    with cyclic extrapolation by fcurve.evaluate. Every channel must be Blender's own value, bit for bit,
    at frames between keys, beyond them and at sub-frames."""
    from rotblend_addon.blender import read
    rng = np.random.default_rng(5)
    ob = bpy.data.objects.new("reader", None)
    bpy.context.scene.collection.objects.link(ob)
    ob.rotation_mode = "QUATERNION"
    ob.animation_data_create()
    ob.animation_data.action = action = channels.new_action("reader")
    fcs = []
    for c in range(4):
        fc = random_curve(rng, action, ("CONSTANT", "LINEAR")[c % 2])
        fc.data_path, fc.array_index = "rotation_quaternion", c
        fcs.append(fc)
    # handles that cross their keys, as importers leave them (Blender corrects them only on an update)
    n = len(fcs[0].keyframe_points)
    left = np.empty(2 * n)
    fcs[0].keyframe_points.foreach_get("handle_left", left)
    left[0::2] += rng.uniform(0, 6, n)
    fcs[0].keyframe_points.foreach_set("handle_left", left)
    fcs[1].keyframe_points[0].interpolation = "SINE"
    fcs[2].modifiers.new("NOISE")
    fcs[3].modifiers.new("CYCLES")
    target = targets.from_names(objects=["reader"])[0]
    prop, curves = read.rotation_curves(target, action, ob.animation_data)
    assert [fc.array_index for fc in curves] == [0, 1, 2, 3]
    assert read.modelled_keys(curves[0]) is not None and read.modelled_keys(curves[1]) is None
    frames = np.concatenate([rng.uniform(-30, 50, 400), np.arange(-25.0, 45.0, 0.25)])
    ours = read.values_at(native, target, prop, curves, frames)
    theirs = np.array([[fc.evaluate(f) for fc in curves] for f in frames])
    assert np.array_equal(ours, theirs)
    assert np.array_equal(read.values_at(None, target, prop, curves, frames), theirs)


def test_bezier_model_refuses_where_blender_plays_no_number(native):
    """A left handle 1e-30 frames before its key and 1e15 above it, the curve extrapolated
    linearly (found by the fuzzer). Blender 3.4 and 4.3 keep that handle, and their slope overflows
    single precision: they play inf, and the model, which follows that arithmetic, refuses to give a
    number there. Blender 4.5 and 5.x (the official builds: 4.4 was not run) move the handle when
    the curve updates: the stored keys play a number, and the model plays the same."""
    action = channels.new_action("overflow")
    fc = channels.of(action).new("location", index=0)
    co = np.array([[-5e-30, 768.0], [8.625, 6.25]])
    fc.keyframe_points.add(2)
    fc.keyframe_points.foreach_set("co", co.ravel())
    for kp in fc.keyframe_points:
        kp.handle_left_type = kp.handle_right_type = "FREE"
    fc.keyframe_points.foreach_set("handle_left", np.array([[-6e-30, 1e15], [6.6875, 6.25]]).ravel())
    fc.keyframe_points.foreach_set("handle_right", (co + [[1.0, 0.0], [1.0, 0.0]]).ravel())
    fc.extrapolation = "LINEAR"
    theirs, k = fc.evaluate(-1e-4), keys_of(fc)
    if bpy.app.version < (4, 4, 0) or bpy.app.version >= (4, 5, 0):
        assert math.isfinite(theirs) == (bpy.app.version >= (4, 5, 0)), theirs
    args = (k["co"], k["handle_left"], k["handle_right"], k["interpolation"], [-1e-4], "LINEAR")
    if math.isfinite(theirs):
        assert native.evaluate_fcurve(*args)[0] == theirs
    else:
        with pytest.raises(ValueError, match=r"frames\[0\]: Blender's evaluation of these keys is not finite there"):
            native.evaluate_fcurve(*args)


def hand_keyed():
    """Two objects keyed by hand, 10 to 30 frames apart with large turns, Euler XYZ and quaternion,
    Bezier; the Euler one holds (two equal keys) and steps (a CONSTANT key) on the way."""
    frames = [1.0, 15.0, 31.0, 52.0, 62.0, 80.0]
    rng = np.random.default_rng(3)
    quats = [Quaternion()]
    for _ in frames[1:]:
        axis = rng.normal(size=3)
        quats.append(Quaternion(axis / np.linalg.norm(axis), math.radians(rng.uniform(50, 120))) @ quats[-1])
    quats[3] = quats[2]  # a hold from 31 to 52 (Euler)
    euler = scenes.keyed_object("hand_euler", "XYZ", frames, quats, "BEZIER", location=False)
    for fc in channels.of(euler.animation_data.action):
        fc.keyframe_points[4].interpolation = "CONSTANT"  # a step from 62 to 80
    quats[3] = Quaternion((0, 0, 1), 0.7) @ quats[2]
    quat = scenes.keyed_object("hand_quat", "QUATERNION", frames, quats, "BEZIER", location=False)
    return [euler, quat], frames


def bake_copy(obs, **options):
    native = __import__("rotblend_addon").native.load()
    return bake.bake(native, [targets.Target(o) for o in obs], BakeOptions(**options))


def test_a_bake_within_a_tolerance_plays_the_bake_with_a_key_every_step(native):
    obs, key_frames = hand_keyed()
    originals = {o.name: o.animation_data.action for o in obs}
    every = np.arange(1.0, 80.01, 1.0)
    per_step = bake_copy(obs)
    wanted = scenes.playback(obs, every)
    for o in obs:  # back to the original, then the same bake with a tolerance
        channels.assign(o, originals[o.name])
    report = bake_copy(obs, tolerance=0.05)
    played = scenes.playback(obs, every)
    for w, p in zip(wanted, played):
        assert max(math.degrees(scenes.angle(a, b)) for a, b in zip(w, p)) <= 0.05
    fit = report["totals"]["fit"]
    assert fit["keys"] == report["totals"]["keys_written"] < per_step["totals"]["keys_written"]
    assert fit["keys_every_step"] == per_step["totals"]["keys_written"]
    assert 0 < fit["max_angle_deg"] <= 0.05
    for o in obs:
        action = o.animation_data.action
        assert action != originals[o.name] and ".rotblend" in action.name  # a copy: the original stays
        prop = "rotation_euler" if o.rotation_mode == "XYZ" else "rotation_quaternion"
        curves = [fc for fc in channels.of(action) if fc.data_path == prop]
        frames = [np.array([kp.co.x for kp in fc.keyframe_points]) for fc in curves]
        for f in frames[1:]:  # one set of key frames for all channels of the rotation
            assert np.array_equal(f, frames[0])
        assert np.isin(key_frames, frames[0]).all()  # every source key is a key
        assert len(frames[0]) < len(every)
        inner = [kp for fc in curves for kp in fc.keyframe_points if kp.co.x not in key_frames]
        assert inner and all(kp.interpolation == "BEZIER" for kp in inner)
        assert all(kp.handle_left_type in ("ALIGNED", "FREE") for kp in inner)
    # the Euler object's hold and step are exact, at sub-frames too
    hold = scenes.playback(obs[:1], np.arange(31.0, 52.01, 0.25))[0]
    assert max(math.degrees(scenes.angle(hold[0], q)) for q in hold) < 1e-4
    step = scenes.playback(obs[:1], np.arange(62.0, 79.9, 0.25))[0]
    assert max(math.degrees(scenes.angle(step[0], q)) for q in step) < 1e-4
    euler_x = next(fc for fc in channels.of(obs[0].animation_data.action) if fc.array_index == 0)
    assert [kp.interpolation for kp in euler_x.keyframe_points if kp.co.x == 62.0] == ["CONSTANT"]
    assert not any(31.0 < kp.co.x < 52.0 or 62.0 < kp.co.x < 80.0 for kp in euler_x.keyframe_points)


def test_the_benchmarks_hand_keyed_scene_bakes_to_two_and_a_half_times_its_key_frames(native):
    # the editable-bake issue's bar, on the benchmark's scene (tests/bench/fit_keys.py): at 0.05
    # degrees, at most 2.5 times the source key frames, a rotation's channels at one frame counted once
    bpy.ops.wm.read_homefile(use_empty=True)
    obs = scenes.hand_keyed_scene()

    def key_frames(o):  # an object's one rotation property
        (frames,) = channels.rotation_key_frames(o).values()
        return frames

    source = {o.name: key_frames(o) for o in obs}
    every = np.arange(source[obs[0].name][0], max(f[-1] for f in source.values()) + 0.01, 1.0)
    originals = {o.name: o.animation_data.action for o in obs}
    bake_copy(obs)
    wanted = scenes.playback(obs, every)
    for o in obs:
        channels.assign(o, originals[o.name])
    bake_copy(obs, tolerance=0.05)
    played = scenes.playback(obs, every)
    for w, p in zip(wanted, played):
        assert max(math.degrees(scenes.angle(a, b)) for a, b in zip(w, p)) <= 0.05
    baked = {o.name: key_frames(o) for o in obs}
    assert all(np.isin(source[n], baked[n]).all() for n in source)
    assert sum(map(len, baked.values())) <= 2.5 * sum(map(len, source.values()))


def test_fits_made_on_all_cores_at_once_are_each_targets_own(native):
    # the fits of a bake's targets run on all cores at once (rotblend.fit_keys_many): each target
    # gets, bit for bit, the keys of a bake of it alone
    bpy.ops.wm.read_homefile(use_empty=True)
    obs = scenes.hand_keyed_scene()
    originals = {o.name: o.animation_data.action for o in obs}
    bake_copy(obs, tolerance=0.05)
    together = {o.name: [keys_of(fc) for fc in channels.of(o.animation_data.action)] for o in obs}
    for o in obs:
        channels.assign(o, originals[o.name])
        bake_copy([o], tolerance=0.05)
        alone = [keys_of(fc) for fc in channels.of(o.animation_data.action)]
        assert len(alone) == len(together[o.name]) > 0
        for a, t in zip(alone, together[o.name]):
            assert all(np.array_equal(a[name], t[name]) for name in a)


def test_tolerance_zero_is_a_key_every_step(native):
    obs, _ = hand_keyed()
    report = bake_copy(obs, tolerance=0.0)
    assert "fit" not in report["totals"]
    # every step a key (80), and keys between where a step turns too fast for Blender's cubic
    keys = [kp.co.x for kp in channels.of(obs[1].animation_data.action).find("rotation_quaternion", index=0)
            .keyframe_points]
    steps = np.arange(keys[0], keys[-1] + 0.5)
    assert len(steps) == 80 and set(steps) <= set(keys) and len(keys) < 1.2 * 80
    assert all(t["subframe"]["max_angle_deg"] < 0.01 for t in report["targets"])


def test_motion_capture_fits_in_a_tenth_of_its_keys(native):
    # the keys a default bake leaves (a key every frame, as imported, but where it mends a quaternion
    # key stored with the other sign: keys between there too, where that frame turns fast)
    importers.open_input(os.path.join(DATA, "cmu_131_01.bvh"), "QUATERNION")
    every_step = bake.bake(native, targets.from_names(), BakeOptions())["totals"]["keys_after"]
    bpy.ops.wm.read_homefile(use_empty=True)
    importers.open_input(os.path.join(DATA, "cmu_131_01.bvh"), "QUATERNION")
    rig = next(o for o in bpy.data.objects if o.pose)
    report = bake.bake(native, targets.from_names(), BakeOptions(tolerance=0.1))
    fit = report["totals"]["fit"]
    per_frame = sum(t["keys_read"] for t in report["targets"])  # a key every frame, as imported
    assert fit["keys_every_step"] == every_step and per_frame <= every_step < 1.01 * per_frame
    assert fit["keys"] * 10 <= per_frame
    # Blender's own playback of every rotation channel written, against the imported keys
    original = bpy.data.actions[report["targets"][0]["original_action"]]
    baked = rig.animation_data.action
    worst = 0.0
    for pb in rig.pose.bones:
        path = pb.path_from_id("rotation_quaternion")
        old = [channels.of(original).find(path, index=c) for c in range(4)]
        new = [channels.of(baked).find(path, index=c) for c in range(4)]
        if old[0] is None:
            continue
        frames = np.array([kp.co.x for kp in old[0].keyframe_points])
        a = np.array([[fc.evaluate(f) for fc in old] for f in frames])
        b = np.array([[fc.evaluate(f) for fc in new] for f in frames])
        worst = max(worst, float(np.degrees(native.rotation_angles(a, b)).max()))
    assert 0.0 < worst <= 0.1


def test_compare_shows_what_a_fit_would_write_and_writes_nothing(native):
    from rotblend_addon.blender import compare
    obs, key_frames = hand_keyed()
    before = {o.name: (o.animation_data.action.name, channels.of(o.animation_data.action)[0].keyframe_points[1].co.y)
              for o in obs}
    report = compare.compare(native, [targets.Target(o) for o in obs], BakeOptions(tolerance=0.05))
    for t in report["targets"]:
        assert len(key_frames) <= t["fit"]["key_frames"] < t["fit"]["samples"] == t["samples"]
        assert 0 < t["fit"]["fit_angle_deg"] <= 0.05
    assert report["totals"]["fit"]["key_frames"] == sum(t["fit"]["key_frames"] for t in report["targets"])
    assert {o.name: (o.animation_data.action.name, channels.of(o.animation_data.action)[0].keyframe_points[1].co.y)
            for o in obs} == before


@pytest.mark.parametrize("tolerance", [0.0, 0.05])
def test_a_jump_between_euler_angle_sets_is_held_up_to_the_jump(native, tolerance):
    # where Blender's own Euler curve passes through Y = 90 degrees, rotblend's path beside it passes
    # from one angle set of its rotations to the other (x + 180, 180 - y, z + 180): the written
    # channels jump there, and Blender, interpolating each channel, would play neither rotation
    obs = [o for o in scenes.hand_keyed_scene() if o.rotation_mode == "XYZ"]
    last = max(kp.co.x for o in obs for fc in channels.of(o.animation_data.action) for kp in fc.keyframe_points)
    report = bake_copy(obs, tolerance=tolerance)
    frames = np.arange(1.0, last + 0.5)
    whole = scenes.playback(obs, frames)
    jumps = 0
    held = {t["target"]: t.get("jumps_held", 0) for t in report["targets"]}
    for o, w in zip(obs, whole):
        before = jumps
        curves = sorted((fc for fc in channels.of(o.animation_data.action) if fc.data_path == "rotation_euler"),
                        key=lambda fc: fc.array_index)
        values = [Euler([fc.evaluate(f) for fc in curves], "XYZ") for f in frames]
        for f in range(len(frames) - 1):
            # a jump: the next frame's angles are not the ones mathutils finds closest to this frame's
            closest = values[f + 1].to_quaternion().to_euler("XYZ", values[f])
            if max(abs(a - b) for a, b in zip(closest, values[f + 1])) < 1e-3:
                continue
            jumps += 1
            turn = scenes.angle(w[f], w[f + 1])
            sub = np.arange(frames[f], frames[f + 1], 1 / 16)
            played = scenes.playback([o], sub)[0]
            # near the arc between the two samples, as any step near gimbal lock is (before: 0.6 to 5.5
            # times the frame's turn off it), and the jump's rotation held just before it
            off = max(scenes.angle(q, w[f]) + scenes.angle(q, w[f + 1]) - turn for q in played)
            assert off < 0.25 * turn
            # the jump's rotation held just before it (a CONSTANT key 0.0125 frame before the point
            # where the angles jump: a sample, or a point between, where the curves of the two sets meet)
            keys = [kp for kp in curves[0].keyframe_points if frames[f] < kp.co.x < frames[f + 1]]
            hold = [n for n, kp in enumerate(keys) if kp.interpolation == "CONSTANT"]
            jump_at = keys[hold[0] + 1].co.x if hold and hold[0] + 1 < len(keys) else frames[f + 1]
            at_jump = scenes.playback([o], [jump_at])[0][0]
            just_before = scenes.playback([o], [jump_at - 0.005])[0][0]
            assert math.degrees(scenes.angle(just_before, at_jump)) < 1e-3
        # the report counts them: each is a CONSTANT key (and there are others between samples, where
        # a path passing beside gimbal lock swings its channels a half turn within a fraction of a frame)
        holds = sum(kp.interpolation == "CONSTANT" for kp in curves[0].keyframe_points)
        assert held[o.name] == holds >= jumps - before
    # the scene has jumps to hold: near gimbal lock which frames the path jumps between depends on the
    # timing of its Euler curves, which Blender 4.x plays a little otherwise (5 in 3.4.1, 4 in 4.3 and 5.2)
    assert jumps >= 4, jumps
    assert any("jump(s) between Euler angle sets" in n for n in report["notes"])


@pytest.mark.parametrize("tolerance", [0.0, 0.05])
def test_fox_plays_the_rebake_between_its_samples(native, tolerance):
    # Khronos' Fox, its three animations (Survey, Walk, Run: quaternion keys at 24 fps, off the frame
    # grid), baked at the default step and with a tolerance: Blender's own evaluation of the keys written
    # (fcurve.evaluate), at every point of the plan, 1/16 frame apart between the samples where it
    # writes, within 0.01 degrees (or the tolerance) of the rebake; and where it keeps Blender's keys,
    # they play as before (before: 150 degrees off at frame 7.06 of Walk, with a tolerance of 0.05)
    importers.open_input(os.path.join(DATA, "Fox.glb"), None)
    options = BakeOptions(tolerance=tolerance, all_actions=True)
    chosen = targets.from_names()
    plans = plan.prepare(native, chosen, options, {"skipped": [], "actions": {}})
    rebaked = rebake.resample(native, plans, options)
    bound = tolerance or 0.01
    report = bake.bake(native, chosen, options)
    entries = {(t["target"], t["original_action"]): t for t in report["targets"]}
    assert len({p.action.name for p in plans}) == 3  # Survey, Walk and Run
    worst = 0.0
    for p, q in zip(plans, rebaked):
        t = entries[(p.target.name, p.action.name)]
        action = bpy.data.actions[t["action"]]
        curves = [channels.of(action).find(p.target.data_path("rotation_quaternion"), index=c) for c in range(4)]
        a, b = p.span
        inside = (p.samples >= p.key_frames[a]) & (p.samples <= p.key_frames[b])
        played = np.array([[fc.evaluate(f) for fc in curves] for f in p.samples[inside]])
        worst = max(worst, float(np.degrees(native.rotation_angles(played, q[inside]).max())))
    assert worst <= bound
    measured = report["totals"]["fit" if tolerance else "subframe"]["max_angle_deg"]
    assert measured <= bound and abs(measured - worst) < 1e-3
