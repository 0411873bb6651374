"""A bake loses nothing it was not asked to change: NLA strips beneath, muted channels, shared actions,
frame ranges, modifiers, and the rest of the F-curves. Each case is checked against Blender's own
playback (frame_set, then the matrix) at quarter frames, before and after."""
import json
import math

import bpy
import numpy as np
import pytest
from mathutils import Quaternion

import channels
import scenes
from rotblend_addon.blender import bake, importers, targets
from rotblend_addon.core.checks import Refusal
from rotblend_addon.core.options import BakeOptions

d = math.radians
FRAMES = np.arange(-4.0, 45.01, 1 / 16)  # every 1/16 frame (motion blur renders sub-frames), and beyond the keys
MULTI = [(1, (0.0, 0.0, 0.0)), (10, (d(70), d(40), d(-20))), (20, (d(10), d(110), d(60))),
         (30, (d(-50), d(30), d(150))), (40, (d(20), d(-40), d(90)))]  # every channel moves: a real rebake


def worst_deg(a, b):
    return max(math.degrees(scenes.angle(x, y)) for x, y in zip(a, b))


def run(obs, **options):
    """Bakes obs (objects) with rotblend's Python API; returns the report."""
    native = __import__("rotblend_addon").native.load()
    return bake.bake(native, [targets.Target(o) for o in obs], BakeOptions(**options))


def no_two_keys_on_a_frame(action):
    for fc in channels.of(action):
        co = np.array([kp.co.x for kp in fc.keyframe_points])
        assert (np.diff(co) > 1e-3).all(), (fc.data_path, fc.array_index)


def curve(action, path, index, keys, interpolation="BEZIER"):
    fc = channels.of(action).new(path, index=index)
    fc.keyframe_points.add(len(keys))
    for kp, (f, v) in zip(fc.keyframe_points, keys):
        kp.co = (f, v)
        kp.interpolation = interpolation
    fc.update()
    return fc


def with_strip(ob, strip_curves, name="spin track", blend="REPLACE"):
    """A track beneath ob's action whose one strip plays strip_curves {(path, index): keys} over 1-40."""
    action = channels.new_action("strip action")
    for (path, index), keys in strip_curves.items():
        curve(action, path, index, keys)
    ad = ob.animation_data or ob.animation_data_create()
    track = ad.nla_tracks.new()
    track.name = name
    strip = track.strips.new("strip", 1, action)
    strip.blend_type = blend
    return track


def test_a_channel_the_action_did_not_key_is_written_only_where_the_rebake_turns_it():
    turned = scenes.keyed("turned", "XYZ", [(f, v[:2] + (0.0,)) for f, v in MULTI])
    channels.of(turned).remove(channels.of(turned).find("rotation_euler", index=2))
    still = scenes.keyed("still", "XYZ", [(f, (v[0], 0.0, 0.0)) for f, v in MULTI], index=0)
    orphan = bpy.data.actions.new("orphan")
    orphan.use_fake_user = True
    r = run([turned, still])
    t = {x["target"]: x for x in r["targets"]}
    assert t["turned"]["new_channels"] == ["rotation_euler[2]"] and "new_channels" not in t["still"]
    assert any("turned: rotation_euler[2] was not keyed" in n for n in r["notes"])
    assert channels.of(turned).find("rotation_euler", index=2) is not None
    assert [fc.array_index for fc in channels.of(still)] == [0]
    assert {"action": "orphan", "owner": None, "why": "not an action of the chosen targets"} in r["actions"]["left_out"]


def test_keys_on_every_frame_bake_every_sample_a_key_and_keep_what_blender_plays_right():
    # a default bake (step 1) of keys on every frame: every sample is a key, and no segment has a sample
    # inside, so there is nothing to write between keys: one-axis spins (two and a half turns), steps,
    # an eased spin, a hold, a muted channel, an NLA strip beneath and a multi-axis quaternion play as
    # before at quarter frames, their keys bit for bit. With a step of 0.25 the multi-axis one is
    # rebaked between its keys, and another, baked over frames 10-20, only there
    frames = range(1, 41)
    spin = scenes.keyed("spin", "XYZ", [(f, (0, 0, 0.4 * f)) for f in frames], index=2)
    steps = scenes.keyed("steps", "XYZ", [(f, (0.3 * f, -0.2 * f, 0.1 * f * f)) for f in frames], "CONSTANT")
    eased = scenes.keyed("eased", "XYZ", [(f, (0, 0.2 * f, 0)) for f in frames], "SINE", "EASE_IN_OUT", index=1)
    held = scenes.keyed("held", "XYZ", [(f, (0.5, 0.2, -0.3) if f <= 20 else (0.5 + 0.3 * (f - 20), 0.2, -0.3))
                                        for f in frames])
    muted = scenes.keyed("muted", "XYZ", [(f, (0.5 * math.sin(f), 0, 0.3 * f)) for f in frames])
    channels.of(muted).find("rotation_euler", index=0).mute = True
    with_strip(spin, {("location", 0): [(1, 0.0), (40, 5.0)]})
    mover = scenes.keyed_object("mover", "QUATERNION", list(map(float, frames)),
                                [Quaternion((1, 0.4 * math.sin(f), 0.3, 0.1 * f)).normalized() for f in frames],
                                interpolation="BEZIER", location=False)
    ranged = scenes.keyed_object("ranged", "QUATERNION", list(map(float, frames)),
                                 [Quaternion((1, 0.3, 0.4 * math.cos(f), 0.1 * f)).normalized() for f in frames],
                                 interpolation="BEZIER", location=False)
    kept = [spin, steps, eased, held, muted, mover]
    before = scenes.playback(kept + [ranged], FRAMES)
    bpy.context.scene.frame_set(30)
    located = spin.matrix_world.translation.x
    snapshots = {o.name: scenes.snapshot(o.animation_data.action) for o in kept}
    r = run(kept)
    after = scenes.playback(kept + [ranged], FRAMES)
    for ob, b, a in zip(kept, before, after):
        assert worst_deg(b, a) < 1e-6, ob.name
        assert scenes.snapshot(ob.animation_data.action) == snapshots[ob.name], ob.name
    assert channels.of(muted).find("rotation_euler", index=0).mute
    bpy.context.scene.frame_set(30)
    assert spin.matrix_world.translation.x == located and spin.animation_data.nla_tracks[0].strips[0].action
    t = {x["target"]: x for x in r["targets"]}
    assert all(t[o.name]["written_channels"] == 0 for o in kept)
    assert t["mover"]["segments"]["kept"] == 39 and t["mover"]["samples"] == 40
    r = run([mover], step=0.25)
    run([ranged], frame_start=10, frame_end=20, step=0.25)
    after = scenes.playback([mover, ranged], FRAMES)
    t = r["targets"][0]
    assert t["segments"]["rebaked_curve"] == 39 and t["samples"] == 157 and t["subframe"]["max_angle_deg"] < 0.01
    assert worst_deg(before[-2], after[0]) > 0.01  # mended between its keys
    at_keys = np.isin(FRAMES, np.arange(1.0, 41.0))
    assert worst_deg(before[-2][at_keys], after[0][at_keys]) < 1e-4  # and still through them
    # a frame range: the rest as it was, its keys bit for bit but for what fcurve.update() recomputes: the
    # AUTO_CLAMPED handles of the keys next to it (9 and 21), by a float's last bit (9e-6 degrees here)
    outside = (FRAMES <= 10) | (FRAMES >= 20)
    assert worst_deg(before[-1][outside], after[1][outside]) < 1e-4 < worst_deg(before[-1], after[1])


# -- NLA strips beneath the action

def test_an_nla_strip_beneath_still_plays_with_the_action():
    # the strip spins Z, the action tilts X: one axis each, Blender already plays the rotation right
    ob = scenes.keyed("tilt", "XYZ", [(1, (0, 0, 0)), (15, (d(40), 0, 0)), (40, (d(-20), 0, 0))], index=0)
    with_strip(ob, {("rotation_euler", 2): [(1, 0.0), (40, d(300))]})
    before = scenes.playback([ob], FRAMES)[0]
    assert worst_deg(before, scenes.playback([ob], [1.0] * len(FRAMES))[0]) > 100  # the spin plays
    r = run([ob])
    after = scenes.playback([ob], FRAMES)[0]
    assert worst_deg(before, after) < 0.01
    assert [fc.array_index for fc in channels.of(ob)] == [0]  # no Y or Z keys to mask the strip
    assert r["targets"][0]["written_channels"] == 0


def test_a_strip_beneath_channels_the_action_does_not_key_is_refused_by_track():
    ob = scenes.keyed("tilt", "XYZ", [(f, v[:2] + (0.0,)) for f, v in MULTI])
    channels.of(ob).remove(channels.of(ob).find("rotation_euler", index=2))
    with_strip(ob, {("rotation_euler", 2): [(1, 0.0), (40, d(300))]})
    before = scenes.snapshot(ob.animation_data.action)
    with pytest.raises(Refusal, match=r"tilt: rotation_euler\[2\] is not keyed in action '.*', and NLA track "
                                      r"'spin track' beneath animates it"):
        run([ob])
    assert scenes.snapshot(ob.animation_data.action) == before


@pytest.mark.parametrize("blend", ["COMBINE", "REPLACE"])
def test_an_action_over_a_strip_combines_with_it_as_before(blend):
    # every channel of the quaternion action keyed: Blender combines (or replaces) the whole rotation;
    # the rebake mends the action's own and combines with the strip the same way
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("rig", "QUATERNION", frames, quats, interpolation="BEZIER", location=False)
    spin = [Quaternion((0, 0, 1), a) for a in (0.0, 1.0, 2.5)]
    with_strip(ob, {("rotation_quaternion", i): [(f, q[i]) for f, q in zip((1, 20, 40), spin)] for i in range(4)})
    ob.animation_data.action_blend_type = blend
    f = np.arange(1.0, 36.01, 0.25)

    def alone(action=None):
        """The action's playback alone (the strip's track muted), or the strip's alone (no action)."""
        ad, track = ob.animation_data, ob.animation_data.nla_tracks[0]
        keep = ad.action
        track.mute, ad.action = action is not None, action
        out = scenes.playback([ob], f)[0]
        track.mute, ad.action = False, keep
        return out

    def combined(strip, action):
        return [(Quaternion(s) @ Quaternion(a)) if blend == "COMBINE" else Quaternion(a) for s, a in zip(strip, action)]

    strip = alone()
    before = scenes.playback([ob], f)[0]
    assert worst_deg(before, combined(strip, alone(ob.animation_data.action))) < 0.01  # how Blender combines
    r = run([ob])
    assert r["targets"][0]["compare"]["max_deviation_deg"] > 1  # the action's own rotation was mended
    after = scenes.playback([ob], f)[0]
    assert worst_deg(after, combined(strip, alone(ob.animation_data.action))) < 0.01
    assert worst_deg(after, before) > 1


# -- muted channels

def test_a_muted_channel_stays_muted_and_out_of_the_blend():
    ob = scenes.keyed("m", "XYZ", [(1, (0, 0, 0)), (20, (d(80), d(50), 0)), (40, (d(-60), d(-30), 0))])
    ob.rotation_euler = (d(15), 0, 0)  # what Blender plays for a muted X
    ac = ob.animation_data.action
    channels.of(ac).find("rotation_euler", index=0).mute = True
    before, keys = scenes.playback([ob], FRAMES)[0], scenes.snapshot(ac)
    run([ob])  # Y alone moves: one axis, as Blender plays it
    baked = ob.animation_data.action
    assert worst_deg(before, scenes.playback([ob], FRAMES)[0]) < 0.01
    assert scenes.snapshot(baked)[("rotation_euler", 0)] == keys[("rotation_euler", 0)]
    assert channels.of(baked).find("rotation_euler", index=0).mute


def test_a_muted_channel_the_rebake_would_turn_is_refused():
    ob = scenes.keyed("m", "XYZ", MULTI)
    channels.of(ob).find("rotation_euler", index=0).mute = True
    muted = r"m: rotation_euler\[0\] is muted, and the rebake of the other channels turns it"
    with pytest.raises(Refusal, match=muted):
        run([ob])


def test_quaternion_output_leaves_a_muted_channel_out():
    ob = scenes.keyed("m", "XYZ", MULTI)
    ob.rotation_euler = (d(15), 0, 0)
    channels.of(ob).find("rotation_euler", index=0).mute = True
    keys = [f for f, _ in MULTI]
    before = scenes.playback([ob], keys)[0]
    run([ob], output_mode="QUATERNION")
    assert ob.rotation_mode == "QUATERNION"
    assert worst_deg(before, scenes.playback([ob], keys)[0]) < 0.01  # at the keys: X held at 15, as Blender played it


# -- shared actions

def test_owners_of_one_action_each_play_their_own_rebake():
    # A and B share one action in other Euler orders; A2 and B2 are their twins with actions of their own
    obs = {n: scenes.keyed(n, "XYZ", MULTI) for n in ("A", "B", "A2", "B2")}
    shared = obs["A"].animation_data.action
    shared.name = "shared"
    channels.assign(obs["B"], shared)
    for n in ("B", "B2"):
        obs[n].rotation_mode = "ZXY"
    for n in ("A2", "B2"):
        channels.assign(obs[n], obs[n].animation_data.action.copy())
    r = run([obs["A"], obs["B"]])
    run([obs["A2"]]), run([obs["B2"]])
    pa, pb, pa2, pb2 = scenes.playback([obs[n] for n in ("A", "B", "A2", "B2")], FRAMES)
    assert worst_deg(pa, pa2) < 1e-4 and worst_deg(pb, pb2) < 1e-4
    assert worst_deg(pa, pb) > 1  # they differ: one copy could not hold both
    names = {obs[n].animation_data.action.name for n in ("A", "B")}
    assert names == {"shared.rotblend.A", "shared.rotblend.B"}
    assert sorted(c["owners"][0] for c in r["actions"]["copies"]) == ["A", "B"]
    assert shared.use_fake_user


def sharing(mode):
    """A keyed in XYZ, and B playing A's action in `mode`."""
    a = scenes.keyed("A", "XYZ", MULTI)
    b = bpy.data.objects.new("B", None)
    bpy.context.scene.collection.objects.link(b)
    channels.assign(b, a.animation_data.action)
    b.rotation_mode = mode
    return a, b


def test_linked_duplicates_share_one_copy():
    a, b = sharing("XYZ")
    r = run([a, b])
    assert a.animation_data.action == b.animation_data.action
    assert a.animation_data.action.name.endswith(".rotblend")
    assert r["actions"]["copies"] == [{"action": a.animation_data.action.name,
                                       "original": r["targets"][0]["original_action"], "owners": ["A", "B"]}]
    pa, pb = scenes.playback([a, b], FRAMES)
    assert worst_deg(pa, pb) < 1e-6
    no_two_keys_on_a_frame(a.animation_data.action)


def test_in_place_refuses_owners_that_need_different_bakes():
    a, b = sharing("ZXY")
    before = scenes.snapshot(a.animation_data.action)
    with pytest.raises(Refusal, match=r"action '.*' is shared by A, B, whose bakes differ"):
        run([a, b], in_place=True)
    assert scenes.snapshot(a.animation_data.action) == before


# -- frame ranges

def handles_set_by_hand(ob):
    for fc in channels.of(ob):
        for n, kp in enumerate(fc.keyframe_points):
            kp.handle_left_type = kp.handle_right_type = "FREE"
            kp.handle_left = (kp.co.x - 2.5, kp.co.y + 0.1 * (n % 3 - 1))
            kp.handle_right = (kp.co.x + 3.5, kp.co.y - 0.15 * (n % 2))
        fc.update()


def key_data(action, below, above):
    """Everything of every key outside (below, above), bit for bit."""
    out = {}
    for fc in channels.of(action):
        out[(fc.data_path, fc.array_index)] = [
            (tuple(float.hex(v) for v in (*kp.co, *kp.handle_left, *kp.handle_right)), kp.handle_left_type,
             kp.handle_right_type, kp.interpolation, kp.easing) for kp in fc.keyframe_points
            if kp.co.x < below or kp.co.x > above]
    return out


@pytest.mark.parametrize("in_place", [False, True])
def test_a_frame_range_leaves_everything_outside_it_as_it_was(in_place):
    ob = scenes.keyed("r", "XYZ", MULTI)
    handles_set_by_hand(ob)
    original = ob.animation_data.action
    outside, before = key_data(original, 15, 35), scenes.playback([ob], FRAMES)[0]
    everything = scenes.snapshot(original)
    r = run([ob], frame_start=15, frame_end=35, in_place=in_place)
    baked = ob.animation_data.action
    assert (baked == original) == in_place
    if not in_place:
        assert scenes.snapshot(original) == everything
    assert key_data(baked, 15, 35) == outside  # keys 1, 10 and 40, bit for bit
    after = scenes.playback([ob], FRAMES)[0]
    kept = (FRAMES <= 20) | (FRAMES >= 30)  # the segments reaching out of the range, and beyond
    assert worst_deg(before[kept], after[kept]) < 0.01
    assert worst_deg(before[~kept], after[~kept]) > 1  # 20-30 was mended
    t = r["targets"][0]
    assert t["frames"] == [20.0, 30.0] and t["left_as_blender_plays"] == [[15.0, 20.0], [30.0, 35.0]]
    assert any("frames 15-20 of the range" in n for n in r["notes"])
    no_two_keys_on_a_frame(baked)


def corner_deg(ob, key, d=1 / 16):
    """The turn of the angular velocity across `key` as Blender plays ob (degrees per frame): each
    side's velocity at the key from the frames d and 2d away on that side (second order)."""
    from scipy.spatial.transform import Rotation
    q = scenes.playback([ob], [key, key - d, key - 2 * d, key + d, key + 2 * d])[0]
    r = Rotation.from_quat(np.asarray(q)[:, [1, 2, 3, 0]])
    side = [(4 * (r[0].inv() * r[n]).as_rotvec() - (r[0].inv() * r[n + 1]).as_rotvec()) / (2 * d) for n in (1, 3)]
    return math.degrees(np.linalg.norm(side[1] + side[0]))  # out of it (+d) minus into it (-d)


@pytest.mark.parametrize("scheme", ["catmull_rom", "squad", "linear"])
def test_a_frame_range_shapes_the_curve_with_the_keys_beyond_it(scheme):
    # inside the range the rebake meets Blender's playback outside it at the range's ends, in pose and,
    # for an interpolating cubic, in motion too (C1: it takes its velocity there from what stays);
    # linear, whose slerps have no tangents to take, is the whole bake's curve there
    ob = scenes.keyed("whole", "XYZ", MULTI)
    part = scenes.keyed("part", "XYZ", MULTI)
    before = {k: corner_deg(part, k) for k in (20.0, 30.0)}
    run([ob], scheme=scheme), run([part], frame_start=20, frame_end=30, scheme=scheme)
    inner = np.arange(20.0, 30.01, 0.25)
    pw, pp = scenes.playback([ob, part], inner)
    if scheme == "linear":  # (its timing at the range's keys read on their two sides: 0.01 degrees apart)
        assert worst_deg(pw, pp) < 0.02
        return
    for k in (20.0, 30.0):  # (before, the whole bake's curve there: 5.0 and 9.4 degrees a frame, catmull_rom)
        assert corner_deg(part, k) < before[k] + 0.03, (k, corner_deg(part, k), before[k])
    assert worst_deg(pw, pp) > 0.5  # the whole bake's curve leaves key 20 its own way, not Blender's


def test_a_frame_range_bspline_meets_blender_at_the_range_ends():
    # the B-spline passes near its keys, not through them: a range's rebake starts and ends on them
    ob = scenes.keyed("b", "XYZ", MULTI)
    near = [19.75, 20.0, 20.25, 29.75, 30.0, 30.25]
    before = scenes.playback([ob], near)[0]
    run([ob], frame_start=20, frame_end=30, scheme="bspline")
    after = scenes.playback([ob], near)[0]
    assert worst_deg(before[[0, 1, 4, 5]], after[[0, 1, 4, 5]]) < 0.01  # outside, and at the ends
    assert worst_deg(before[[2, 3]], after[[2, 3]]) < 4  # a quarter frame inside: no jump


@pytest.mark.parametrize("step,start,end", [(0.3, None, None), (0.7, 2.5, 37.3), (1.0, 9.9999999, 30.0000001)])
def test_no_two_keys_on_one_frame(step, start, end):
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("s", "ZXY", frames, quats, interpolation="BEZIER")
    cyc = scenes.keyed_object("c", "QUATERNION", frames, quats, interpolation="BEZIER")
    for fc in channels.of(cyc):
        if fc.data_path == "rotation_quaternion":
            fc.modifiers.new("CYCLES")
    run([ob, cyc], step=step, frame_start=start, frame_end=end)
    for o in (ob, cyc):
        no_two_keys_on_a_frame(o.animation_data.action)


# -- modifiers

def test_bake_modifiers_bakes_a_noise_at_every_sample_and_says_so():
    ob = scenes.keyed("n", "XYZ", MULTI)
    noise = channels.of(ob).find("rotation_euler", index=1).modifiers.new("NOISE")
    noise.scale, noise.strength = 2.0, 0.6
    every = np.arange(1.0, 40.01, 1.0)
    before = scenes.playback([ob], every)[0]
    r = run([ob], bake_modifiers=True, timing="keys")
    baked = ob.animation_data.action
    assert worst_deg(before, scenes.playback([ob], every)[0]) < 0.01  # the noise is there, sample by sample
    assert not any(m.type == "NOISE" for fc in channels.of(baked) for m in fc.modifiers)
    assert r["targets"][0]["modifiers_baked"] == [{"channel": "rotation_euler[1]", "modifier": "NOISE",
                                                   "frames": [1.0, 40.0]}]
    assert any(m.type == "NOISE" for fc in channels.of(bpy.data.actions[r["targets"][0]["original_action"]])
               for m in fc.modifiers)  # the original keeps it


def test_a_modifier_reaching_out_of_the_frame_range_is_not_baked_away():
    ob = scenes.keyed("n", "XYZ", MULTI)
    channels.of(ob).find("rotation_euler", index=1).modifiers.new("NOISE")
    with pytest.raises(Refusal, match=r"n: rotation_euler\[1\]'s NOISE modifier plays outside the frame range"):
        run([ob], bake_modifiers=True, frame_start=15, frame_end=35)


def test_a_cycles_modifier_stays_when_modifiers_are_baked():
    ob = scenes.keyed("c", "XYZ", MULTI[:-1] + [(40, (0.0, 0.0, 0.0))])
    for fc in channels.of(ob):
        fc.modifiers.new("CYCLES")
    run([ob], bake_modifiers=True)
    assert all([m.type for m in fc.modifiers] == ["CYCLES"] for fc in channels.of(ob))


# -- the smaller promises

def test_rekey_thins_rotation_channels_only():
    ob = scenes.keyed("k", "XYZ", [(f, (0.1 * f, 0, 0)) for f in range(1, 21)], index=0)
    for f in range(1, 21):
        ob.delta_rotation_euler = (0.01 * f, 0, 0)
        ob.keyframe_insert("delta_rotation_euler", index=0, frame=f)
    importers.rekey_rotations(4)
    ac = ob.animation_data.action
    assert len(channels.of(ac).find("rotation_euler", index=0).keyframe_points) == 6
    assert len(channels.of(ac).find("delta_rotation_euler", index=0).keyframe_points) == 20


def test_euler_output_stays_on_the_solution_of_the_curves_it_replaces():
    # through Y = 90 degrees; the other solution (x + 180, 180 - y, z + 180) is the same rotation
    keys = [(1, (d(60), 0, 0)), (10, (d(60), d(85), d(20))), (20, (d(60), d(95), d(-30))), (30, (d(100), d(60), d(10)))]
    ob = scenes.keyed("g", "XYZ", keys)
    f = np.arange(1.0, 30.01)  # the samples (between two of them, a jump to it is held: test_fit)
    before = np.array([[fc.evaluate(x) for x in f] for fc in channels.of(ob)])
    run([ob])
    after = np.array([[fc.evaluate(x) for x in f] for fc in channels.of(ob)])
    assert np.degrees(np.abs(after - before)).max() < 90  # the other solution is 180 away in X and Z
    assert np.allclose(after[:, -1], keys[-1][1], atol=1e-6)


def test_quaternion_output_can_go_back_to_the_original_action():
    ob = scenes.keyed("q", "ZXY", MULTI)
    original = ob.animation_data.action
    before = scenes.playback([ob], FRAMES)[0]
    r = run([ob], output_mode="QUATERNION")
    assert ob.rotation_mode == "QUATERNION" and ob["rotblend_original_rotation_mode"] == "ZXY"
    assert r["targets"][0]["original_rotation_mode"] == "ZXY"
    assert any("plays again in rotation mode ZXY" in n for n in r["notes"])
    ob.animation_data.action, ob.rotation_mode = original, ob["rotblend_original_rotation_mode"]
    assert worst_deg(before, scenes.playback([ob], FRAMES)[0]) < 1e-6


def test_the_report_counts_f_curve_points_read_and_written():
    ob = scenes.keyed("p", "XYZ", MULTI)
    r = run([ob], step=0.5)
    t = r["targets"][0]
    points = sum(len(fc.keyframe_points) for fc in channels.of(ob))
    # a key at each sample (and keys between where a step turns too fast for Blender's cubic, and a
    # CONSTANT one just before each jump between Euler angle sets), the same frames in every channel
    keys = [kp.co.x for kp in channels.of(ob)[0].keyframe_points]
    assert {1 + 0.5 * n for n in range(t["samples"])} <= set(keys)
    assert t["key_frames"] == 5 and t["keys_read"] == 15 and t["samples"] == 79
    assert t["keys_written"] == t["keys_after"] == points == 3 * len(keys)
    assert r["totals"]["keys_written"] == points
    json.dumps(r)  # the report is JSON as it is


@pytest.mark.parametrize("easing", ["EASE_OUT", "EASE_IN_OUT"])
def test_an_elastic_turn_about_one_axis_is_kept_bit_for_bit(easing):
    # every channel keyed ELASTIC, Z alone changing: Blender wobbles X and Y too (its elastic amplitude
    # is absolute), the easing the animator chose; the one-axis turn is kept as it is. Beside it, the
    # same on two axes is a real multi-axis turn, rebaked
    keys = [(1, (d(10), d(20), 0.0)), (20, (d(10), d(20), d(90))), (40, (d(10), d(20), d(30)))]
    one = scenes.keyed("one", "XYZ", keys, "ELASTIC", easing)
    two = scenes.keyed("two", "XYZ", [(f, (v[0], v[2], v[2])) for f, v in keys], "ELASTIC", easing)
    fc = channels.of(one).find("rotation_euler", index=0)
    inside = FRAMES[(FRAMES > 1) & (FRAMES < 20)]
    assert max(abs(fc.evaluate(f) - d(10)) for f in inside) > d(10)  # keyed still, it wobbles
    before, keyed = scenes.playback([one, two], FRAMES), scenes.snapshot(one.animation_data.action)
    r = run([one, two])
    after = scenes.playback([one, two], FRAMES)
    t = {x["target"]: x for x in r["targets"]}
    assert t["one"]["written_channels"] == 0 and t["one"]["segments"]["kept"] == 2
    assert scenes.snapshot(one.animation_data.action) == keyed and worst_deg(before[0], after[0]) == 0
    assert t["two"]["written_channels"] == 3 and worst_deg(before[1], after[1]) > 1
