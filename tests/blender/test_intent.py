"""The first rule: a default bake keeps what the animator meant (turns, steps, holds, easing, handles,
LINEAR keys, keys off the step grid) and mends only what per-channel interpolation gets wrong for
rotations. Every case is checked against Blender's own playback (frame_set, then matrix_basis) at
every 1/16 frame, before and after the bake, or against an independent formula at the samples."""
import json
import math

import bpy
import numpy as np
import pytest
from mathutils import Quaternion
from scipy.spatial.transform import Rotation

import channels
import scenes
from scenes import angle, keyed

SCHEMES = ("catmull_rom", "linear", "bspline", "squad", "c2")
EASINGS = ("SINE", "QUAD", "CUBIC", "QUART", "QUINT", "EXPO", "CIRC", "BACK", "BOUNCE", "ELASTIC")
TOLERANCE = math.radians(0.01)


def bone(name, mode, keys, **kw):
    arm = bpy.data.objects.new(name, bpy.data.armatures.new(name))
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    b = arm.data.edit_bones.new("b")
    b.head, b.tail = (0, 0, 0), (0, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    return arm, keyed(name, mode, keys, holder=arm.pose.bones["b"], **kw)


def quarters(first, last, margin=2.0):
    return np.arange(first - margin, last + margin + 1e-9, 0.25)


def sixteenths(first, last, margin=2.0):
    """Every 1/16 frame (motion blur renders sub-frames), and beyond the keys by the margin."""
    return np.arange(first - margin, last + margin + 1e-9, 1 / 16)


def bake_keeps_playback(holders, owners, frames, **options):
    """Bakes (default options unless given) and returns each holder's largest angle, at `frames`,
    between Blender's playback before and after."""
    before = scenes.playback(holders, frames)
    scenes.select_only(*owners)
    assert bpy.ops.rotblend.bake(**options) == {"FINISHED"}
    after = scenes.playback(holders, frames)
    return [max(angle(a, b) for a, b in zip(x, y)) for x, y in zip(before, after)]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_one_axis_spins_keep_their_turns(scheme):
    # a wheel, a prop and an axis-angle spinner, each going round 180.5 to 3600 degrees between two keys
    # with Blender's default BEZIER keys, and a pose bone: any scheme plays them exactly as Blender did
    holders = []
    for deg in (180.5, 360, 540, 720, 3600):
        a = math.radians(deg)
        holders.append(keyed(f"wheel_{deg}", "XYZ", [(1, (0.3, 0, 0)), (25, (0.3, 0, a)), (40, (0.3, 0, a - 1))]))
        holders.append(keyed(f"prop_{deg}", "ZXY", [(1, (0, 0, 0.5)), (9, (a, 0, 0.5))]))
        holders.append(keyed(f"axis_{deg}", "AXIS_ANGLE", [(1, (0, 0.6, 0.8, 0)), (13, (a, 0.6, 0.8, 0))]))
    arm, pb = bone("rig", "YXZ", [(1, (0, 0, 0)), (20, (0, math.radians(720), 0.2))])
    owners = [h for h in holders] + [arm]
    worst = bake_keeps_playback(holders + [pb], owners, sixteenths(1, 40), scheme=scheme)
    assert max(worst) < TOLERANCE, [(h.name, math.degrees(w)) for h, w in zip(holders + [pb], worst)]
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    assert all(t["segments"]["rebaked_curve"] == 0 for t in report["targets"])  # nothing needed mending


def test_every_easing_and_hand_set_handles_on_one_axis_play_as_before():
    # Y alone keyed, X standing at 0.5: one axis. (With X and Z keyed ELASTIC too, Blender's ELASTIC
    # wobbles them by its amplitude even between equal keys: that is no longer one axis.)
    holders = []
    keys = [(1, (0.5, 0, 0)), (15, (0.5, 2.1, 0)), (30, (0.5, 0.7, 0))]
    for e in EASINGS:
        for ease in ("EASE_IN", "EASE_OUT", "EASE_IN_OUT"):
            holders.append(keyed(f"{e}_{ease}", "XYZ", keys, interpolation=e, easing=ease, index=1))
    for handle in ("FREE", "ALIGNED"):
        ob = keyed(f"hand_{handle}", "XYZ", keys, index=1)
        y = channels.of(ob).find("rotation_euler", index=1)
        for kp, dy in zip(y.keyframe_points, (1.5, -0.8, 0.4)):  # overshooting, lopsided handles
            kp.handle_left_type = kp.handle_right_type = handle
            kp.handle_right = (kp.co.x + 4, kp.co.y + dy)
            kp.handle_left = (kp.co.x - 2, kp.co.y - 0.3 * dy)
        y.update()
        holders.append(ob)
    worst = bake_keeps_playback(holders, holders, sixteenths(1, 30))
    assert max(worst) < TOLERANCE, [(h.name, math.degrees(w)) for h, w in zip(holders, worst) if w >= TOLERANCE]


def test_easing_about_one_axis_plays_as_before_on_pose_bones_and_other_modes():
    # the same one-axis easing on pose bones (Euler Z alone), on quaternion objects (w and z alone keyed,
    # with the same easing: Blender's path stays on the great circle) and on axis-angle (the angle alone)
    arm = bpy.data.objects.new("rig", bpy.data.armatures.new("rig"))
    bpy.context.scene.collection.objects.link(arm)
    bpy.context.view_layer.objects.active = arm
    bpy.ops.object.mode_set(mode="EDIT")
    for e in EASINGS:
        b = arm.data.edit_bones.new(e)
        b.head, b.tail = (0, 0, 0), (0, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    holders = [keyed(e, "ZXY", [(1, (0.3, 0, 0)), (15, (0.3, 0, 2.1)), (30, (0.3, 0, 0.7))], interpolation=e,
                     easing="EASE_IN_OUT", holder=arm.pose.bones[e], index=2) for e in EASINGS]
    for e in ("SINE", "BACK", "ELASTIC", "BOUNCE"):
        z = [Quaternion((0, 0, 1), a) for a in (0.0, 2.1, 0.7)]
        q = keyed(f"q_{e}", "QUATERNION", [(1, z[0]), (15, z[1]), (30, z[2])], interpolation=e, easing="EASE_OUT",
                  index=0)
        holders.append(keyed(f"q_{e}", "QUATERNION", [(1, z[0]), (15, z[1]), (30, z[2])], interpolation=e,
                             easing="EASE_OUT", holder=q, index=3))
        holders.append(keyed(f"aa_{e}", "AXIS_ANGLE", [(1, (0.0, 0.6, 0.8, 0)), (15, (2.1, 0.6, 0.8, 0)),
                                                        (30, (0.7, 0.6, 0.8, 0))], interpolation=e, easing="EASE_IN",
                             index=0))
    owners = [arm] + [h for h in holders if isinstance(h, bpy.types.Object)]
    worst = bake_keeps_playback(holders, owners, sixteenths(1, 30))
    assert max(worst) < TOLERANCE, [(h.name, math.degrees(w)) for h, w in zip(holders, worst) if w >= TOLERANCE]


@pytest.mark.parametrize("mode", ("XYZ", "QUATERNION", "AXIS_ANGLE"))
def test_stepped_keys_stay_steps_bit_for_bit(mode):
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("blocking", mode, frames, quats, interpolation="CONSTANT", location=False)
    before = scenes.snapshot(ob.animation_data.action)
    worst = bake_keeps_playback([ob], [ob], sixteenths(frames[0], frames[-1]))
    assert worst[0] < 1e-6
    assert scenes.snapshot(ob.animation_data.action) == before  # the same keys, still CONSTANT


def hold_scene(mode):
    """Large multi-axis keys with a hold (two equal keys) between frames 12 and 24."""
    eulers = [(0, 0, 0), (1.6, 0.9, -0.4), (1.6, 0.9, -0.4), (-0.3, 2.2, 1.1), (0.8, 0.1, 2.5)]
    quats = [Rotation.from_euler("xyz", e).as_quat()[[3, 0, 1, 2]] for e in eulers]
    return [1.0, 12.0, 24.0, 33.0, 45.0], [Quaternion(q) for q in quats]


@pytest.mark.parametrize("scheme,timing", [(s, t) for s in SCHEMES for t in ("keys", "scheme")
                                           if (s, t) != ("linear", "scheme")])  # that one is constant speed
def test_a_hold_between_large_multi_axis_keys_holds_and_is_arrived_at_gently(scheme, timing):
    frames, quats = hold_scene("XYZ")
    obs = [scenes.keyed_object(f"hold_{m}", m, frames, quats, interpolation="BEZIER", location=False)
           for m in ("XYZ", "QUATERNION")]
    scenes.select_only(*obs)
    assert bpy.ops.rotblend.bake(scheme=scheme, timing=timing, step=0.25) == {"FINISHED"}
    t = quarters(frames[0], frames[-1], margin=0)
    for q in scenes.playback(obs, t):
        hold = (t >= 12) & (t <= 24)
        drift = max(angle(a, q[np.searchsorted(t, 12)]) for a in q[hold])
        assert drift < TOLERANCE
        step = [angle(a, b) for a, b in zip(q[:-1], q[1:])]  # per quarter frame
        i, j = np.searchsorted(t, 12), np.searchsorted(t, 24)
        # zero angular velocity into and out of the hold: the quarter frames next to it move far less
        # than the curve's fastest, and less than the ones before them (a stop, not a crash into the hold)
        assert step[i - 1] < 0.1 * max(step) and step[j] < 0.1 * max(step), (step[i - 1], step[j], max(step))
        assert step[i - 1] < step[i - 2] < step[i - 3] and step[j] < step[j + 1] < step[j + 2]


@pytest.mark.parametrize("mode", ("QUATERNION", "XYZ", "AXIS_ANGLE"))
def test_linear_multi_axis_keys_are_constant_speed_great_arcs(mode):
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("lin", mode, frames, quats, interpolation="LINEAR", location=False)
    keys = scenes.playback([ob], frames)[0]
    dense = np.unique(np.concatenate([np.arange(frames[0], frames[-1], 1 / 16), frames]))
    turns = scenes.path_turns(scenes.playback([ob], dense)[0], np.searchsorted(dense, frames))
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(step=0.25) == {"FINISHED"}
    t = quarters(frames[0], frames[-1], margin=0)
    want = scenes.along_turns(keys, turns, t, frames)
    got = scenes.playback([ob], t)[0]
    assert max(angle(a, b) for a, b in zip(got, want)) < TOLERANCE


def test_a_quaternion_sign_flip_is_mended_the_short_way():
    frames = [1.0, 11.0, 21.0]
    quats = [Quaternion((0, 0, 1), 0.2), -Quaternion((0.3, 0, 1), 1.0), Quaternion((0, 0.2, 1), 1.9)]
    ob = scenes.keyed_object("flip", "QUATERNION", frames, quats, interpolation="BEZIER", location=False)
    t = quarters(frames[0], frames[-1], margin=0)
    before = scenes.playback([ob], t)[0]
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    after = scenes.playback([ob], t)[0]
    turned = lambda q: sum(angle(a, b) for a, b in zip(q[:-1], q[1:]))  # noqa: E731
    first = t <= 11
    assert turned(before[first]) > math.radians(250)  # Blender spins the long way
    short = angle(tuple(quats[0]), tuple(quats[1]))
    assert turned(after[first]) < 1.05 * short  # the rebake takes the short way, about as straight as it goes
    for f, q in zip(frames, quats):
        assert angle(after[np.searchsorted(t, f)], tuple(q)) < 1e-6


def test_asked_for_the_keys_turn_a_quaternion_sign_flip_stays_as_blender_plays_it():
    frames = [1.0, 11.0, 21.0]
    quats = [Quaternion((0, 0, 1), 0.2), -Quaternion((0, 0, 1), 1.0), Quaternion((0, 0, 1), 1.9)]
    ob = scenes.keyed_object("flip", "QUATERNION", frames, quats, interpolation="BEZIER", location=False)
    worst = bake_keeps_playback([ob], [ob], sixteenths(frames[0], frames[-1]), quaternion_turns="keys")
    assert worst[0] < TOLERANCE


@pytest.mark.parametrize("eps", [0.0, 1e-6])
def test_a_sign_flip_through_zero_stays_as_blender_plays_it(eps, native):
    # a key and (nearly) its negation: Blender's channels pass through zero (within 1e-6) at frame 6, and
    # a quaternion of no length Blender plays as 180 degrees about X (rotblend.played_quats), so its
    # path jumps there; no rotation vector follows a jump, and the bake leaves the segment as it is
    frames = [1.0, 11.0]
    quats = [Quaternion((1, 0, 0, 0)), Quaternion((-1, eps, 0, 0))]
    ob = scenes.keyed_object("through_zero", "QUATERNION", frames, quats, interpolation="BEZIER", location=False)
    if eps == 0:
        bpy.context.scene.frame_set(6)
        assert tuple(ob.rotation_quaternion) == (0, 0, 0, 0)
        shown = scenes.playback([ob], [6.0])[0][0]
        assert angle(shown, tuple(native.played_quats(np.zeros((1, 4)))[0])) < 1e-6
    worst = bake_keeps_playback([ob], [ob], sixteenths(frames[0], frames[-1]))
    assert worst[0] < TOLERANCE
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    assert report["targets"][0]["segments"]["kept"] == 1, report["targets"][0]["segments"]


@pytest.mark.parametrize("scheme", SCHEMES)
def test_holds_at_both_ends_and_inside_hold_exactly(scheme):
    eulers = [(0, 0, 0), (0, 0, 0), (1.6, 0.9, -0.4), (1.6, 0.9, -0.4), (-0.3, 2.2, 1.1), (-0.3, 2.2, 1.1)]
    frames = [1.0, 6.0, 14.0, 20.0, 29.0, 35.0]
    quats = [Quaternion(Rotation.from_euler("xyz", e).as_quat()[[3, 0, 1, 2]]) for e in eulers]
    obs = [scenes.keyed_object(f"holds_{m}", m, frames, quats, interpolation="BEZIER", location=False)
           for m in ("XYZ", "QUATERNION", "AXIS_ANGLE")]
    scenes.select_only(*obs)
    assert bpy.ops.rotblend.bake(scheme=scheme, step=0.25) == {"FINISHED"}
    t = quarters(frames[0], frames[-1], margin=0)
    for ob, q in zip(obs, scenes.playback(obs, t)):
        for a, b in ((1, 6), (14, 20), (29, 35)):
            held = (t >= a) & (t <= b)
            first = q[np.searchsorted(t, a)]
            assert max(angle(x, first) for x in q[held]) < TOLERANCE, (ob.name, a)
        for f, key in zip(frames, quats):  # and every key is where it was keyed
            assert angle(q[np.searchsorted(t, f)], tuple(key)) < 1e-5, (ob.name, f)


def chord_progress(ob, prop, frames, t):
    """Blender's own timing of each segment, by an independent formula: the channels' motion
    (fcurve.evaluate) projected on the segment's chord."""
    curves = [fc for fc in channels.of(ob) if fc.data_path == prop]
    v = np.array([[fc.evaluate(x) for fc in curves] for x in t])
    k = np.clip(np.searchsorted(frames, t, side="right") - 1, 0, len(frames) - 2)
    a = np.array([[fc.evaluate(frames[i]) for fc in curves] for i in k])
    b = np.array([[fc.evaluate(frames[i + 1]) for fc in curves] for i in k])
    return k, np.einsum("ij,ij->i", v - a, b - a) / np.einsum("ij,ij->i", b - a, b - a)


def velocity(ob, f, dt):
    """Blender's angular velocity of ob over [f, f + dt] (body frame, radians per frame), by frame_set."""
    a, b = Rotation.from_quat(np.asarray(scenes.playback([ob], [f, f + dt])[0])[:, [1, 2, 3, 0]])
    return (a.inv() * b).as_rotvec() / dt


@pytest.mark.parametrize("scheme", ("linear", "catmull_rom"))
def test_multi_axis_bezier_segments_take_the_schemes_path_at_blenders_timing(native, scheme):
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("curve", "QUATERNION", frames, quats, interpolation="BEZIER", location=False)
    keys = np.array([tuple(q) for q in scenes.playback([ob], frames)[0]])
    dt = 0.002  # baked frames this close: their secants are the curve's tangents to a fraction of a percent
    blender_speed = [np.linalg.norm(velocity(ob, f - dt, 2 * dt)) for f in frames[1:-1]]  # central
    k, s = chord_progress(ob, "rotation_quaternion", frames, np.arange(frames[0], frames[-1], 0.5))
    assert (s >= 0).all() and (s <= 1).all()  # BEZIER keys with automatic handles do not overshoot
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(scheme=scheme, step=0.02) == {"FINISHED"}  # the finest: Blender 4+ merges finer
    # the path: every baked frame lies on the scheme's own curve through the keys (rotblend.resample,
    # checked against scipy in tests/python), somewhere in its segment
    t = np.arange(frames[0], frames[-1], 0.5)
    got = scenes.playback([ob], t)[0]
    f = np.asarray(frames)
    for i, g in zip(np.searchsorted(f, t, side="right") - 1, got):
        lo, hi = f[i], f[i + 1]
        for _ in range(6):  # a finer and finer grid around the nearest point
            grid = np.linspace(lo, hi, 41)
            d = [angle(g, c) for c in native.resample(f, keys, grid, scheme=scheme, tangents="clamped")]
            n = int(np.argmin(d))
            lo, hi = grid[max(n - 1, 0)], grid[min(n + 1, 40)]
        assert min(d) < 1e-5, (i, min(d))
    # the timing: each key is passed at Blender's own angular speed there, and the velocity has no
    # jump at a key (C1), where Blender's curves have none either; both within 5% (docs/what-a-bake-keeps.md: the speed
    # is read from Blender's curves a thousandth of a frame from the key, and written as float32 keys)
    for n, key in enumerate(frames[1:-1]):
        into, out = velocity(ob, key - dt, dt), velocity(ob, key, dt)
        if scheme == "linear":  # slerp turns a corner at each key, at Blender's speed on both sides
            assert np.linalg.norm(into) == pytest.approx(blender_speed[n], rel=0.05)
            assert np.linalg.norm(out) == pytest.approx(blender_speed[n], rel=0.05)
        else:
            assert np.linalg.norm(velocity(ob, key - dt, 2 * dt)) == pytest.approx(blender_speed[n], rel=0.05)
            assert np.linalg.norm(out - into) < 0.05 * np.linalg.norm(out)


def test_keys_off_the_step_grid_are_reproduced_exactly():
    # glTF-like keys every 0.64 frame and a coarse step: every key pose is still a baked sample
    frames = list(1.0 + 0.64 * np.arange(6))
    quats = [Quaternion((1, 0.2 * n, 0.5), 0.4 * n) for n in range(6)]
    ob = scenes.keyed_object("offgrid", "QUATERNION", frames, quats, interpolation="LINEAR", location=False)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(step=8) == {"FINISHED"}
    got = scenes.playback([ob], frames)[0]
    assert max(angle(a, tuple(q)) for a, q in zip(got, quats)) < 1e-6
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    assert report["targets"][0]["compare"]["key_fidelity_rebaked_max_deg"] < 1e-4


@pytest.mark.parametrize("mode,output_mode", [("XYZ", "KEEP"), ("QUATERNION", "KEEP"), ("XYZ", "QUATERNION")])
@pytest.mark.parametrize("timing", ("keys", "scheme"))
def test_a_cycle_loops_seamlessly_and_keeps_looping(mode, output_mode, timing):
    # a walk-cycle-like loop: the last key is the first again, a Cycles modifier on every channel
    eulers = [(0, 0, 0), (0.7, 0.3, 0), (0.1, 0.9, 0.5), (-0.5, 0.2, 0.1), (0, 0, 0)]
    frames = [1.0, 9.0, 17.0, 25.0, 33.0]
    quats = [Quaternion(Rotation.from_euler("xyz", e).as_quat()[[3, 0, 1, 2]]) for e in eulers]
    ob = scenes.keyed_object("walk", mode, frames, quats, interpolation="BEZIER", location=False)
    for fc in channels.of(ob):
        fc.modifiers.new("CYCLES")
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(output_mode=output_mode, step=0.25, timing=timing) == {"FINISHED"}
    baked = [fc for fc in channels.of(ob) if "rotation" in fc.data_path]
    assert baked and all([m.type for m in fc.modifiers] == ["CYCLES"] for fc in baked)
    period = frames[-1] - frames[0]
    t = np.arange(frames[0], frames[-1] + 1e-9, 0.25)
    one, two = scenes.playback([ob], t)[0], scenes.playback([ob], t + period)[0]
    assert max(angle(a, b) for a, b in zip(one, two)) < TOLERANCE  # it goes on looping past the last key
    # no jump at the seam: the step across it is like its neighbours
    around = scenes.playback([ob], frames[-1] + np.arange(-1, 1.01, 0.25))[0]
    step = [angle(a, b) for a, b in zip(around[:-1], around[1:])]
    assert max(step) < 1.5 * min(step)
    # seamless: the angular velocity changes no more across the seam than across a key inside the loop,
    # where the curve is C1 (the change per quarter frame is the curve's own acceleration)
    def kink(f):
        r = Rotation.from_quat(np.asarray(scenes.playback([ob], f + np.array([-0.25, 0.0, 0.25]))[0])[:, [1, 2, 3, 0]])
        into, out_of = (r[0].inv() * r[1]).as_rotvec(), (r[1].inv() * r[2]).as_rotvec()
        assert np.linalg.norm(into) > math.radians(0.1)  # it moves through there
        return np.linalg.norm(into - out_of)
    assert kink(frames[-1]) < 2 * max(kink(f) for f in frames[1:-1])


def test_keys_on_every_frame_are_read_between_them_too():
    # motion capture style: LINEAR keys on every frame. Blender's Euler channels are not a great arc
    # between two frames (several move), so they are rebaked as slerp; a one-channel spin stays
    frames = [float(f) for f in range(1, 13)]
    quats = [Quaternion(Rotation.from_euler("xyz", [0.3 * f, 0.2 * f, -0.1 * f]).as_quat()[[3, 0, 1, 2]])
             for f in range(12)]
    mocap = scenes.keyed_object("mocap", "XYZ", frames, quats, interpolation="LINEAR", location=False)
    spin = keyed("spin", "XYZ", [(f, (0, 0, 0.4 * f)) for f in frames], interpolation="LINEAR", index=2)
    before = scenes.snapshot(spin.animation_data.action)
    keys = scenes.playback([mocap], frames)[0]
    turns = scenes.path_turns(scenes.playback([mocap], np.arange(1, 12.001, 1 / 16))[0], np.arange(0, 177, 16))
    scenes.select_only(mocap, spin)
    assert bpy.ops.rotblend.bake(step=0.25) == {"FINISHED"}
    t = np.arange(1, 12.001, 0.25)
    got = scenes.playback([mocap], t)[0]
    want = scenes.along_turns(keys, turns, t, frames)
    assert max(angle(a, b) for a, b in zip(got, want)) < 1e-6
    assert scenes.snapshot(spin.animation_data.action) == before
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    mocap_segments = next(x for x in report["targets"] if x["target"] == "mocap")["segments"]
    assert mocap_segments["rebaked_linear"] == 11 and mocap_segments["kept"] == 0


def side_velocities(ob, key, d=1 / 16):
    """Blender's angular velocity (radians per frame, the key's frame) into and out of `key` as it plays
    ob, each from the frames d and 2d away on that side (second order)."""
    q = scenes.playback([ob], [key, key - d, key - 2 * d, key + d, key + 2 * d])[0]
    r = Rotation.from_quat(np.asarray(q)[:, [1, 2, 3, 0]])
    return [(4 * (r[0].inv() * r[n]).as_rotvec() - (r[0].inv() * r[n + 1]).as_rotvec()) / (2 * d * s)
            for n, s in ((1, -1), (3, 1))]


def test_a_rebaked_segment_leaves_a_kept_one_with_its_motion():
    # one axis (Z, kept as Blender plays it), then multi-axis (rebaked): at their key the rebake leaves
    # with the velocity the kept segment arrives with, as Blender's own curves do (before: 2.75 degrees
    # a frame apart there). (With timing 'scheme' the one-axis segment is re-timed: no junction.)
    d = math.radians
    ob = keyed("junction", "XYZ", [(1, (0, 0, 0)), (10, (0, 0, d(90))), (20, (d(40), d(20), d(120))),
                                   (30, (d(10), d(-30), d(200)))])
    into, _ = side_velocities(ob, 10.0)
    (worst,) = bake_keeps_playback([ob], [ob], sixteenths(1, 10, margin=0))
    assert worst < 1e-6  # the kept segment plays as before
    into_after, out = side_velocities(ob, 10.0)
    assert np.linalg.norm(into_after - into) < 1e-6
    assert math.degrees(np.linalg.norm(out - into)) < 0.02, math.degrees(np.linalg.norm(out - into))


def test_a_mended_long_way_meets_its_neighbours_in_motion_too():
    # a quaternion key stored with the other sign between a segment Blender plays on the arc (kept) and
    # a multi-axis one: the mended short way is timed by the scheme, warped to meet both at their speeds
    d = math.radians
    q = [Quaternion((0, 0, 1), 0.0), Quaternion((0, 0, 1), d(60)), -Quaternion((0, 0, 1), d(120)),
         -Quaternion((0, 0, 1), d(170)) @ Quaternion((1, 0, 0), d(30))]
    ob = scenes.keyed_object("longway", "QUATERNION", [1.0, 10.0, 20.0, 30.0], q, "BEZIER", location=False)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    for key in (10.0, 20.0):
        into, out = side_velocities(ob, key)
        assert math.degrees(np.linalg.norm(out - into)) < 0.02, (key, math.degrees(np.linalg.norm(out - into)))
    t = np.arange(10.0, 20.0, 0.25)
    steps = [angle(a, b) for a, b in zip(*(scenes.playback([ob], x)[0] for x in (t, t + 0.25)))]
    assert sum(steps) < 1.01 * angle(tuple(q[1]), tuple(q[2]))  # the short way, no detour



def way_and_acceleration(quats, dt):
    """The angle a played curve turns through (degrees), and its largest angular acceleration (degrees
    per frame^2: the change of speed from one sample interval, dt long, to the next)."""
    r = Rotation.from_quat(np.asarray(quats)[:, [1, 2, 3, 0]])
    speed = np.degrees((r[:-1].inv() * r[1:]).magnitude()) / dt
    return speed.sum() * dt, np.abs(np.diff(speed)).max() / dt


@pytest.mark.parametrize("mode", ("QUATERNION", "XYZ"))
def test_a_slow_segment_after_a_fast_one_takes_no_loop(mode):
    # large keys, 149 degrees in 4 frames, then 69 degrees in 17: the scheme's own Catmull-Rom tangent at
    # the key between them carries the fast motion into the slow segment, which loops out and back
    # (182 degrees of way); clamped, it turns about as far as Blender's path does, and no more sharply
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("large", mode, frames, quats, interpolation="BEZIER", location=False)
    dt = 1 / 16
    inside = np.arange(frames[2], frames[3] + 1e-9, dt)[1:-1]  # the slow segment, its keys' corners apart
    blender_way, blender_acceleration = way_and_acceleration(scenes.playback([ob], inside)[0], dt)
    scenes.select_only(ob)
    ways = {}
    for tangents in ("scheme", "clamped"):  # the second bake bakes the source again (its copy replaced)
        assert bpy.ops.rotblend.bake(tangents=tangents) == {"FINISHED"}
        ways[tangents], acceleration = way_and_acceleration(scenes.playback([ob], inside)[0], dt)
    assert ways["scheme"] > 2.3 * blender_way
    assert ways["clamped"] < 1.15 * blender_way
    assert acceleration < blender_acceleration
