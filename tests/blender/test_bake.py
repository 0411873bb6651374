"""Baking objects and pose bones in every rotation mode, checked against mathutils and against
rotblend.resample called directly; the original animation is never lost."""
import json
import math

import bpy
import numpy as np
import pytest
from mathutils import Quaternion

import channels
import scenes
from rotblend_addon.blender import bake, plan, rebake, targets
from rotblend_addon.core import report as report_mod
from rotblend_addon.core import steps
from rotblend_addon.core.options import BakeOptions
from scenes import MODES, angle, holder_quaternion

FRAMES, QUATS = scenes.key_rotations()


def all_targets():
    """One object per rotation mode and an armature with one bone per mode."""
    obs = [scenes.keyed_object(f"ob_{m}", m, FRAMES, QUATS) for m in MODES]
    arm = scenes.armature("rig", MODES, FRAMES, QUATS)
    scenes.select_only(*obs, arm)
    holders = [(o, o) for o in obs] + [(arm, arm.pose.bones[f"bone_{m}"]) for m in MODES]
    return holders


def shown(holders, frames):
    """What Blender shows for each holder at each frame, as quaternions."""
    out = {id(h): [] for _, h in holders}
    for f in frames:
        bpy.context.scene.frame_set(int(math.floor(f)), subframe=f - math.floor(f))
        for _, h in holders:
            out[id(h)].append(holder_quaternion(h))
    return out


def dense(frames, per_frame=16):
    """frames and per_frame sub-frames between each, for reading Blender's own path (its turns)."""
    return np.unique(np.concatenate([np.arange(frames[0], frames[-1], 1 / per_frame), frames]))


def oracle_turns(holders):
    """Each holder's turn per key segment, read from Blender's own playback by scenes.path_turns."""
    path = dense(FRAMES)
    at = np.searchsorted(path, FRAMES)
    return [scenes.path_turns(q, at) for q in scenes.playback([h for _, h in holders], path)]


def test_linear_keys_bake_to_constant_speed_great_arcs_along_blenders_own_turns():
    # LINEAR keys: every scheme bakes them as slerp, along the turn Blender's own channels make
    holders = all_targets()
    keys = shown(holders, FRAMES)  # the key rotations as Blender shows them
    turns = oracle_turns(holders)
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    frames = np.arange(FRAMES[0], FRAMES[-1] + 1)
    baked = scenes.playback([h for _, h in holders], frames)
    for n, (_, h) in enumerate(holders):
        want = scenes.along_turns([tuple(q) for q in keys[id(h)]], turns[n], frames, FRAMES)
        worst = max(angle(a, b) for a, b in zip(baked[n], want))
        assert worst < 1e-6, (h.name, h.rotation_mode, worst)
    # every target kept its mode
    assert all(h.rotation_mode in MODES for _, h in holders)


@pytest.mark.parametrize("method,scheme,knots,tangents", [
    ("geodesic", "catmull_rom", "time", "clamped"), ("geodesic", "catmull_rom", "time", "scheme"),
    ("geodesic", "bspline", "time", "clamped"), ("geodesic", "squad", "uniform", "clamped"),
    ("geodesic", "squad", "uniform", "scheme"), ("quaternion", "catmull_rom", "time", "clamped"),
    ("expmap", "linear", "time", "clamped"), ("euler", "catmull_rom", "uniform", "clamped"),
    ("matrix", "bspline", "time", "clamped"), ("geodesic", "c2", "time", "clamped"),
    ("geodesic", "c2", "uniform", "clamped")])
def test_bake_matches_rotblend_resample(native, method, scheme, knots, tangents):
    # BEZIER keys with the scheme's own timing: the bake is rotblend.resample along Blender's turns, with
    # the bake's tangents (clamped unless asked)
    holders = all_targets()
    for ob in {o for o, _ in holders}:
        for fc in channels.of(ob):
            for kp in fc.keyframe_points:
                kp.interpolation = "BEZIER"
    keys = shown(holders, FRAMES)
    turns = oracle_turns(holders)
    given = {} if tangents == "clamped" else {"tangents": tangents}
    assert bpy.ops.rotblend.bake(method=method, scheme=scheme, knots=knots, timing="scheme", step=0.5,
                                 **given) == {"FINISHED"}
    frames = np.arange(FRAMES[0], FRAMES[-1] + 0.25, 0.5)
    baked = shown(holders, frames)
    for n, (_, h) in enumerate(holders):
        kq = np.array([tuple(q) for q in keys[id(h)]])
        # method euler blends in the target's own order where it has one (the default)
        order = h.rotation_mode if h.rotation_mode in scenes.EULER_MODES else "XYZ"
        want = native.resample(FRAMES, kq, frames, method=method, scheme=scheme, knots=knots, order=order,
                               turns=turns[n], tangents=tangents)
        if method == "euler" and h.rotation_mode not in scenes.EULER_MODES:
            continue  # keys read from quaternion/axis-angle curves; Blender shows the same rotations (checked above)
        worst = max(angle(got, Quaternion(w)) for got, w in zip(baked[id(h)], want))
        assert worst < 1e-6, (h.name, worst)
        if scheme != "bspline":  # interpolating: the original keys come back at their frames
            for f, q in zip(FRAMES, keys[id(h)]):
                assert angle(baked[id(h)][int(round((f - FRAMES[0]) / 0.5))], q) < 1e-6


def test_default_bake_keeps_the_original_action_and_touches_only_rotation():
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, interpolation="BEZIER")
    original = ob.animation_data.action
    before = scenes.snapshot(original)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    baked = ob.animation_data.action
    assert baked is not original and baked.name == original.name + ".rotblend"
    assert original.use_fake_user
    assert scenes.snapshot(original) == before  # the original, bit for bit
    after = scenes.snapshot(baked)
    for path in ("location", "scale"):
        for i in range(3):
            assert after[(path, i)] == before[(path, i)]
    steps = int(FRAMES[-1] - FRAMES[0]) + 1
    written = 0
    for i in range(3):
        keys = after[("rotation_euler", i)]
        x = [float.fromhex(k[0]) for k in keys]
        assert sum(f.is_integer() for f in x) == steps  # every step a key, and keys between where it turns fast
        # BEZIER keys with the curve's own slopes: each handle a third of the way to the neighbouring key
        for before, k, (prev, here, nxt) in zip(keys, keys[1:-1], zip(x, x[1:], x[2:])):
            if k[-1] == "BEZIER":
                assert abs(float.fromhex(k[4]) - (here + (nxt - here) / 3)) < 1e-4
            if before[-1] == "BEZIER":
                assert abs(float.fromhex(k[2]) - (here - (here - prev) / 3)) < 1e-4
        # and where Blender's curve passes Y = 90 degrees (in 4.x here, with its handles), a CONSTANT
        # key 1/80 frame before the next, where it jumps between angle sets (test_fit)
        held = [i for i, k in enumerate(keys) if k[-1] == "CONSTANT"]
        assert all(abs(x[i + 1] - x[i] - 0.0125) < 1e-5 for i in held)
        assert sum(k[-1] == "BEZIER" for k in keys) == len(keys) - 1 - len(held)
        written += len(keys)
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    # beside it, the report as a person reads it, from its first line: the summary, then the target
    text = bpy.data.texts["rotblend report"]
    assert text.current_line_index == 0
    lines = text.as_string().splitlines()
    assert lines[0] == report_mod.summary_line(report) and lines[2].startswith(report["targets"][0]["target"])
    assert f"{report['targets'][0]['keys_written']:,} keys written" in lines[2]
    assert report["totals"]["targets"] == 1 and report["targets"][0]["key_frames"] == len(FRAMES)
    assert report["targets"][0]["keys_read"] == 3 * len(FRAMES)  # F-curve points, as those written
    assert report["targets"][0]["keys_written"] == written
    subframe = report["targets"][0]["subframe"]
    assert subframe["max_angle_deg"] < 0.01 and subframe["points_per_frame"] == 16


def test_between_its_samples_a_default_bake_plays_rotblends_curve(native):
    # Blender plays the keys between them too (motion blur renders sub-frames): at every point of the
    # plan (1/16 frame apart where it writes) Blender's playback of the bake (frame_set, the matrix) is
    # within 0.01 degrees of the rebake there, and the report says how far it is
    holders = all_targets()
    for ob in {o for o, _ in holders}:
        for fc in channels.of(ob):
            for kp in fc.keyframe_points:
                kp.interpolation = "BEZIER"
    plans = plan.prepare(native, targets.from_names(), BakeOptions(), {"skipped": [], "actions": {}})
    rebaked = rebake.resample(native, plans, BakeOptions())
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    report = {t["target"]: t for t in json.loads(bpy.data.texts["rotblend report.json"].as_string())["targets"]}
    assert len(plans) == len(holders) == len(report)
    for p, q in zip(plans, rebaked):
        played = scenes.playback([p.target.holder], p.samples)[0]
        worst = max(math.degrees(angle(a, b)) for a, b in zip(played, q))
        assert worst < 0.01, (p.target.name, worst)
        assert abs(report[p.target.name]["subframe"]["max_angle_deg"] - worst) < 1e-4
        gaps = np.diff(p.samples)
        assert p.fine.sum() > 15 * p.sample_count * 0.9 and gaps.max() <= 1 / 16 + 1e-9
    # the keys' handles are the bake's own: FREE or ALIGNED, so that Blender, recomputing automatic
    # handles (fcurve.update(), an edit in the Graph Editor), leaves them where they are
    for ob in {o for o, _ in holders}:
        for fc in channels.of(ob.animation_data.action):
            if "rotation" not in fc.data_path:
                continue
            bezier = [kp for kp in fc.keyframe_points if kp.interpolation == "BEZIER"]
            assert bezier and all(kp.handle_right_type in ("FREE", "ALIGNED") for kp in bezier), fc.data_path
            before = [tuple(kp.handle_left) + tuple(kp.handle_right) for kp in fc.keyframe_points]
            fc.update()
            after = [tuple(kp.handle_left) + tuple(kp.handle_right) for kp in fc.keyframe_points]
            assert max(abs(a - b) for x, y in zip(before, after) for a, b in zip(x, y)) < 1e-6


def test_pose_mode_bakes_the_selected_bones_only():
    arm = scenes.armature("rig", ("XYZ", "QUATERNION", "ZXY"), FRAMES, QUATS)
    before = scenes.snapshot(arm.animation_data.action)
    scenes.select_only(arm)
    bpy.ops.object.mode_set(mode="POSE")
    for b in arm.data.bones:
        channels.select_bone(arm, b.name, b.name == "bone_QUATERNION")
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    bpy.ops.object.mode_set(mode="OBJECT")
    after = scenes.snapshot(arm.animation_data.action)
    changed = {k[0] for k in after if after[k] != before.get(k)}
    assert changed == {'pose.bones["bone_QUATERNION"].rotation_quaternion'}


def test_frame_range_keeps_keys_outside_it():
    ob = scenes.keyed_object("ob", "QUATERNION", FRAMES, QUATS)
    before = scenes.snapshot(ob.animation_data.action)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(use_frame_range=True, frame_start=9, frame_end=30, step=0.5) == {"FINISHED"}
    after = scenes.snapshot(ob.animation_data.action)
    for i in range(4):
        old, new = before[("rotation_quaternion", i)], after[("rotation_quaternion", i)]
        frame = lambda k: float.fromhex(k[0])  # noqa: E731
        assert [k for k in new if frame(k) < 9] == [k for k in old if frame(k) < 9]
        assert [k for k in new if frame(k) > 30] == [k for k in old if frame(k) > 30]
        inside = [frame(k) for k in new if 9 <= frame(k) <= 30]
        assert inside == list(np.arange(9, 30.25, 0.5))


def test_a_one_axis_spin_bakes_to_itself_turns_and_all():
    # keys that turn 3 full times about Z, LINEAR, the first 720 degrees up: Blender already plays each
    # segment on its great arc at constant speed, so a bake keeps every key as it was
    frames = [1.0, 11.0, 21.0, 31.0, 41.0, 51.0, 61.0]
    quats = [Quaternion((0, 0, 1), a) for a in np.radians([0, 170, 340, 510, 680, 850, 1020])]
    ob = scenes.keyed_object("spin", "XYZ", frames, quats, location=False)
    z = channels.of(ob).find("rotation_euler", index=2)
    z.keyframe_points[0].co.y += 4 * math.pi
    z.update()
    before = scenes.snapshot(ob.animation_data.action)
    scenes.select_only(ob)
    for scheme in ("linear", "catmull_rom"):
        assert bpy.ops.rotblend.bake(scheme=scheme, in_place=True) == {"FINISHED"}
        assert scenes.snapshot(ob.animation_data.action) == before


def test_quaternion_keys_with_the_other_sign_take_the_short_way():
    frames = [1.0, 2.0, 3.0]
    quats = [Quaternion((0, 0, 1), 0.2), -Quaternion((0, 0, 1), 0.4), Quaternion((0, 0, 1), 0.6)]
    ob = scenes.keyed_object("flip", "QUATERNION", frames, quats, location=False)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(scheme="linear", step=0.1) == {"FINISHED"}
    steps = []
    prev = None
    for f in np.arange(1, 3.01, 0.1):
        bpy.context.scene.frame_set(int(f), subframe=f - int(f))
        q = holder_quaternion(ob)
        if prev is not None:
            steps.append(angle(q, prev))
        prev = q
    assert max(steps) < 0.021  # 0.2 rad per frame, 0.02 per sample: no 180-degree spin


def test_output_mode_quaternion_switches_the_target_and_leaves_the_original():
    ob = scenes.keyed_object("ob", "ZXY", FRAMES, QUATS)
    original = ob.animation_data.action
    keys = shown([(ob, ob)], FRAMES)[id(ob)]
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(output_mode="QUATERNION") == {"FINISHED"}
    assert ob.rotation_mode == "QUATERNION"
    baked = ob.animation_data.action
    assert {fc.data_path for fc in channels.of(baked)} == {"rotation_quaternion", "location", "scale"}
    assert {fc.data_path for fc in channels.of(original)} == {"rotation_euler", "location", "scale"}
    again = shown([(ob, ob)], FRAMES)[id(ob)]
    assert max(angle(a, b) for a, b in zip(keys, again)) < 1e-6


def test_in_place_writes_into_the_original_action():
    ob = scenes.keyed_object("ob", "AXIS_ANGLE", FRAMES, QUATS)
    original = ob.animation_data.action
    n_actions = len(bpy.data.actions)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(in_place=True) == {"FINISHED"}
    assert ob.animation_data.action is original and len(bpy.data.actions) == n_actions
    # a key every step (36), and LINEAR keys between where a step turns too far for Blender's chord
    keys = [kp.co[0] for kp in channels.of(original).find("rotation_axis_angle", index=0).keyframe_points]
    assert set(range(1, 37)) <= set(keys) and len(keys) > 36


def test_bake_modifiers_bakes_through_them():
    ob = scenes.keyed_object("ob", "XYZ", FRAMES, QUATS, location=False)
    fc = channels.of(ob).find("rotation_euler", index=1)
    fc.modifiers.new("NOISE").strength = 0.5
    frames = np.arange(FRAMES[0], FRAMES[-1] + 1)
    want = shown([(ob, ob)], frames)[id(ob)]  # Blender's own, noise and all
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(bake_modifiers=True, scheme="linear") == {"FINISHED"}
    baked = ob.animation_data.action
    assert not any(len(c.modifiers) for c in channels.of(baked))
    keys = [kp.co[0] for kp in channels.of(ob).find("rotation_euler", index=1).keyframe_points]
    assert set(frames) <= set(keys)  # every sample a key (and keys between, where the noise turns fast)
    assert len(channels.of(bpy.data.actions["obAction"]).find("rotation_euler", index=1).modifiers) == 1
    # keys were read at the union of key frames, through the noise: those frames come back exactly
    got = shown([(ob, ob)], FRAMES)[id(ob)]
    for f, q in zip(FRAMES, got):
        assert angle(q, want[int(f - FRAMES[0])]) < 1e-6


def test_operator_is_registered_for_undo_and_in_the_menus():
    from rotblend_addon.blender import operators
    assert {"REGISTER", "UNDO"} <= set(bpy.types.ROTBLEND_OT_bake.bl_options)
    # the Object and Pose menus share this Animation submenu; the Graph Editor's Key menu too
    assert operators.menu_entry in bpy.types.VIEW3D_MT_object_animation._dyn_ui_initialize()
    assert operators.menu_entry in bpy.types.GRAPH_MT_key._dyn_ui_initialize()
    assert bpy.types.VIEW3D_PT_rotblend.bl_category == "rotblend"
    assert bpy.types.GRAPH_PT_rotblend.bl_space_type == "GRAPH_EDITOR"


@pytest.mark.parametrize("n", [0, 1, 2, 7])
def test_add_keys_makes_the_keys_keyframe_points_add_makes(n):
    """write.add_keys adds keys one and then the rest (sparing the allocator's zeroing): every property
    of them is what one keyframe_points.add gives, into a cleared curve and after keys already there."""
    from rotblend_addon.blender import write
    props = [p.identifier for p in bpy.types.Keyframe.bl_rna.properties if p.identifier != "rna_type"]
    action = channels.new_action("add_keys")

    def keys(fc):
        return [{p: (tuple(getattr(k, p)) if p in ("co", "co_ui", "handle_left", "handle_right") else getattr(k, p))
                 for p in props} for k in fc.keyframe_points]

    for before in (0, 3):
        made = []
        for index, add in enumerate((lambda kps: kps.add(n), lambda kps: write.add_keys(kps, n))):
            fc = channels.of(action).new(f"location_{before}", index=index)
            kps = fc.keyframe_points
            kps.add(4)  # keys with other properties, then cleared
            for i, k in enumerate(kps):
                k.co = (i, i * 0.5)
                k.interpolation, k.handle_left_type, k.handle_right_type = "CONSTANT", "VECTOR", "FREE"
                k.select_control_point = False
            kps.clear()
            for i in range(before):
                kps.insert(i, 0.25 * i)
            add(kps)
            assert len(kps) == before + n
            made.append(keys(fc))
        assert made[0] == made[1]
        if n:  # what the defaults are: add's own, not the cleared keys'
            new = made[1][before]
            assert (new["interpolation"], new["handle_left_type"], new["handle_right_type"]) == \
                ("BEZIER", "AUTO_CLAMPED", "AUTO_CLAMPED")
            assert new["select_control_point"]


def test_a_bake_stopped_while_it_fits_changes_nothing(native):
    # what Esc does to a bake run from the panel (operators.py): its steps closed in the middle of the
    # fitting, with fits running on the core's workers; every action as it was, no copy, nothing assigned
    scenes.hand_keyed_scene(objects=5)
    before = {a.name: scenes.snapshot(a) for a in bpy.data.actions}
    played = {o.name: o.animation_data.action for o in bpy.data.objects if o.animation_data}
    run = bake.bake_steps(native, targets.from_names(), BakeOptions(tolerance=0.05))
    seen = []
    for step in run:
        seen.append(step)
        if step[0] == "fitting":
            break
    run.close()
    assert seen[0][0] == "reading" and seen[-1][0] == "fitting" and seen[-1][1] < seen[-1][2], seen
    assert {a.name: scenes.snapshot(a) for a in bpy.data.actions} == before
    assert {o.name: o.animation_data.action for o in bpy.data.objects if o.animation_data} == played
    # and run to the end, the same steps bake it: each phase in turn, the writing last
    phases = []
    report = steps.drain(bake.bake_steps(native, targets.from_names(), BakeOptions(tolerance=0.05)),
                         lambda *s: phases.append(s[0]))
    assert [p for n, p in enumerate(phases) if n == 0 or phases[n - 1] != p] == \
        ["reading", "resampling", "fitting", "writing"]
    assert report["totals"]["targets"] == 5 and all(o.animation_data.action.name.endswith(".rotblend")
                                                   for o in bpy.data.objects if o.animation_data)
