"""rotblend.compare in real Blender: Blender's known artifacts are measured, the table is the report,
and nothing in the animation changes."""
import json
import math

import bpy
import numpy as np
import pytest
from mathutils import Euler, Quaternion

import channels
import scenes


def two_keys_170_degrees():
    ob = scenes.keyed_object("ob", "QUATERNION", [0.0, 40.0],
                             [Quaternion(), Quaternion((0, 0, 1), math.radians(170))], location=False)
    scenes.select_only(ob)
    return ob


def table_and_report():
    rows = [(r.target, r.max_deviation, r.frame, r.corner_blender, r.corner_rebaked, r.long_way)
            for r in bpy.context.scene.rotblend.compare_rows]
    report = json.loads(bpy.data.texts["rotblend compare.json"].as_string())
    return rows, report


def test_nlerp_deviation_of_blenders_linear_keys_and_constant_rebaked_speed():
    two_keys_170_degrees()
    assert bpy.ops.rotblend.compare(method="geodesic", scheme="linear") == {"FINISHED"}
    _, report = table_and_report()
    s = report["targets"][0]["series"]
    # Blender blends the 4 components linearly (nlerp): at a quarter of the segment, with the keys 170
    # degrees apart about one axis, it has turned 2 atan2(u sin 85, (1 - u) + u cos 85) instead of u 170
    u, half = 0.25, math.radians(85)
    nlerp = 2 * math.atan2(u * math.sin(half), (1 - u) + u * math.cos(half))
    expected = math.degrees(u * 2 * half - nlerp)
    assert expected == pytest.approx(6.73, abs=0.01)
    assert s["deviation_deg"][s["frames"].index(10.0)] == pytest.approx(expected, abs=1e-4)
    c = report["targets"][0]["compare"]
    assert c["linear_speed_ratio_rebaked"] == pytest.approx(1.0, abs=1e-6)  # LINEAR keys: the rebake's speed
    assert c["linear_speed_ratio_blender"] > 1.2  # nlerp is slow at the ends and fast in the middle
    # halfway, (q0 + q1) / 2 of unit quaternions 85 degrees apart on the 3-sphere has norm cos 42.5
    assert c["min_norm"] == pytest.approx(math.cos(half / 2), abs=1e-6)
    assert c["long_way_segments"] == 0


def test_a_sign_flip_is_a_long_way_segment():
    q = [Quaternion((0, 0, 1), a) for a in (0.0, 0.5, 1.0, 1.5)]
    q[2] = -q[2]  # same rotation, other sign: Blender turns the long way into and out of key 2
    ob = scenes.keyed_object("flip", "QUATERNION", [1.0, 5.0, 9.0, 13.0], q, location=False)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.compare() == {"FINISHED"}
    rows, report = table_and_report()
    t = report["targets"][0]
    assert t["series"]["long_way_segments_at"] == [5.0, 9.0]
    assert t["compare"]["long_way_segments"] == 2 and rows[0][5] == 2
    assert t["compare"]["max_deviation_deg"] > 170  # the long way round, against the rebake's short way


def test_the_table_is_what_the_report_says_worst_first():
    frames, quats = scenes.key_rotations()
    obs = [scenes.keyed_object(f"ob_{m}", m, frames, quats, interpolation=i)
           for m, i in (("XYZ", "BEZIER"), ("QUATERNION", "LINEAR"), ("AXIS_ANGLE", "BEZIER"))]
    scenes.select_only(*obs)
    assert bpy.ops.rotblend.compare() == {"FINISHED"}
    rows, report = table_and_report()
    assert len(rows) == 3
    for row, t in zip(rows, report["targets"]):
        c = t["compare"]
        assert row[0] == t["target"]
        assert row[1] == pytest.approx(c["max_deviation_deg"], rel=1e-6)
        assert row[2] == c["frame_of_max_deviation"]
        assert row[3] == pytest.approx(c["max_corner_blender"], rel=1e-6)
        assert row[4] == pytest.approx(c["max_corner_rebaked"], rel=1e-6)
    assert [r[1] for r in rows] == sorted((r[1] for r in rows), reverse=True)
    bezier = next(t for t in report["targets"] if t["object"] == "ob_XYZ")
    assert bezier["compare"]["max_deviation_deg"] > 1  # default-style keys stray from the rebake
    assert bezier["compare"]["euler_jumps"] == 0


def test_compare_changes_no_fcurve():
    frames, quats = scenes.key_rotations()
    ob = scenes.keyed_object("ob", "ZXY", frames, quats, interpolation="BEZIER")
    arm = scenes.armature("rig", ("QUATERNION", "YZX"), frames, quats)
    scenes.select_only(ob, arm)
    before = {a.name: scenes.snapshot(a) for a in bpy.data.actions}
    actions = {o.name: o.animation_data.action.name for o in (ob, arm)}
    assert bpy.ops.rotblend.compare(step=0.5) == {"FINISHED"}
    assert {a.name: scenes.snapshot(a) for a in bpy.data.actions} == before
    assert {o.name: o.animation_data.action.name for o in (ob, arm)} == actions


def test_bake_report_carries_the_summary_and_the_ghost_plays_the_original():
    frames, quats = scenes.key_rotations()
    arm = scenes.armature("rig", ("QUATERNION", "XYZ"), frames, quats, interpolation="BEZIER")
    original = arm.animation_data.action
    skin = bpy.data.objects.new("skin", bpy.data.meshes.new("skin"))  # a character's mesh, deformed by the rig
    bpy.context.scene.collection.objects.link(skin)
    skin.parent = arm
    skin.modifiers.new("Armature", "ARMATURE").object = arm
    skin.data.materials.append(bpy.data.materials.new("skin material"))
    scenes.select_only(arm)
    assert bpy.ops.rotblend.bake(ghost=True) == {"FINISHED"}
    ghost_skin = bpy.data.objects["skin.original"]
    assert ghost_skin.parent.name == "rig.original" and ghost_skin.modifiers["Armature"].object.name == "rig.original"
    assert [m.name for m in ghost_skin.data.materials] == ["rotblend ghost"]
    assert [m.name for m in skin.data.materials] == ["skin material"] and skin.modifiers["Armature"].object == arm
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    assert report["ghosts"] == ["rig.original"]
    assert {"max_deviation_deg", "max_corner_blender", "max_corner_rebaked", "long_way_segments", "min_norm"} <= \
        set(report["targets"][0]["compare"])
    ghost = bpy.data.objects["rig.original"]
    assert ghost.animation_data.action is original and arm.animation_data.action is not original
    assert ghost.data is not arm.data and ghost.delta_location.x > 0 and tuple(ghost.color)[:3] != (1, 1, 1)
    # the ghost shows the original motion: at every frame its bones turn as the original action does
    bpy.context.scene.frame_set(20)
    pb = ghost.pose.bones["bone_QUATERNION"]
    fcs = [channels.of(original).find(pb.path_from_id("rotation_quaternion"), index=i) for i in range(4)]
    want = Quaternion([fc.evaluate(20) for fc in fcs]).normalized()
    assert scenes.angle(pb.matrix_basis.to_quaternion(), want) < 1e-6
    with pytest.raises(RuntimeError, match="ghost: plays the original action"):
        bpy.ops.rotblend.bake(ghost=True, in_place=True)
    # the ghost is left unselected, and never baked: selected with the rig, it is skipped, and says why
    assert not ghost.select_get() and not ghost_skin.select_get()
    scenes.select_only(arm, ghost, ghost_skin)
    assert bpy.ops.rotblend.bake() == {"FINISHED"}
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    assert ghost.animation_data.action is original and "rig.original.original" not in bpy.data.objects
    assert {x["target"] for x in report["skipped"] if x["why"].startswith("a ghost of ")} >= \
        {"rig.original", "rig.original: bone 'bone_QUATERNION'", "skin.original"}
    assert not any(t["target"].startswith("rig.original") for t in report["targets"])
    # the rig's object, whose bones are baked, has no rotation keys of its own: nothing said of it
    assert not any(x["target"] == "rig" for x in report["skipped"])


def test_the_ghost_keeps_the_modes_of_the_original_when_the_bake_switches_to_quaternions():
    frames, quats = scenes.key_rotations()
    arm = scenes.armature("rig", ("ZXY",), frames, quats)
    original = arm.animation_data.action
    scenes.select_only(arm)
    assert bpy.ops.rotblend.bake(ghost=True, output_mode="QUATERNION") == {"FINISHED"}
    assert arm.pose.bones["bone_ZXY"].rotation_mode == "QUATERNION"
    pb = bpy.data.objects["rig.original"].pose.bones["bone_ZXY"]
    assert pb.rotation_mode == "ZXY"
    bpy.context.scene.frame_set(20)
    fcs = [channels.of(original).find(pb.path_from_id("rotation_euler"), index=i) for i in range(3)]
    want = Euler([fc.evaluate(20) for fc in fcs], "ZXY").to_quaternion()
    assert scenes.angle(pb.matrix_basis.to_quaternion(), want) < 1e-6


def test_the_intent_measures_turns_holds_and_corners():
    from scipy.spatial.transform import Rotation
    # a hold between large multi-axis keys (BEZIER), a quaternion sign flip, LINEAR corners
    eulers = [(0, 0, 0), (1.6, 0.9, -0.4), (1.6, 0.9, -0.4), (-0.3, 2.2, 1.1)]
    quats = [Quaternion(Rotation.from_euler("xyz", e).as_quat()[[3, 0, 1, 2]]) for e in eulers]
    hold = scenes.keyed_object("hold", "XYZ", [1.0, 12.0, 24.0, 33.0], quats, interpolation="BEZIER", location=False)
    q = [Quaternion((0, 0, 1), a) for a in (0.0, 0.6, 1.2)]
    q[1] = -q[1]
    flip = scenes.keyed_object("flip", "QUATERNION", [1.0, 11.0, 21.0], q, interpolation="BEZIER", location=False)
    corner = scenes.keyed_object("corner", "QUATERNION", [1.0, 9.0, 13.0, 30.0], quats, interpolation="LINEAR",
                                 location=False)
    scenes.select_only(hold, flip, corner)
    assert bpy.ops.rotblend.compare() == {"FINISHED"}
    _, report = table_and_report()
    t = {x["target"]: x for x in report["targets"]}
    s, c = t["hold"]["series"], t["hold"]["compare"]
    assert s["segment_kinds"] == ["curve", "hold", "curve"] and s["segment_kept"] == [False, True, False]
    assert c["hold_drift_blender_deg"] < 1e-4 and c["hold_drift_rebaked_deg"] < 1e-4
    assert s["hold_drift_rebaked_deg"][0] is None  # no hold there
    # the rebake keeps each segment's turn, as Blender's channels make it
    assert s["turns_rebaked_deg"] == pytest.approx(s["turns_blender_deg"], abs=1e-3)
    # Blender turns the long way into and out of the flipped key; the rebake the short way
    s = t["flip"]["series"]
    assert min(s["turns_blender_deg"]) > 180 and max(s["turns_rebaked_deg"]) < 40
    # corners at LINEAR keys, recomputed with scipy from Blender's own playback: each side's velocity at the
    # key from the two frames next to it there (to second order: r(t) = log(key^-1 q(t)) = w t + c t^2)
    s = t["corner"]["series"]
    frames = s["frames"]

    def velocity(key, near):
        r = Rotation.from_quat(np.array(scenes.playback([corner], [key, *near])[0])[:, [1, 2, 3, 0]])
        (t1, t2), r1, r2 = np.subtract(near, key), (r[0].inv() * r[1]).as_rotvec(), (r[0].inv() * r[2]).as_rotvec()
        return (r1 * t2 ** 2 - r2 * t1 ** 2) / (t1 * t2 * (t2 - t1))
    for n, key in enumerate((9.0, 13.0), start=1):
        i = frames.index(key)
        jump = velocity(key, frames[i + 1:i + 3]) - velocity(key, [frames[i - 1], frames[i - 2]])
        assert s["corners_blender_deg_per_frame"][n] == pytest.approx(math.degrees(np.linalg.norm(jump)), rel=1e-3)
    assert s["corners_blender_deg_per_frame"][0] == 0
    ratios = s["linear_speed_ratio_rebaked"]  # LINEAR segments only: the middle one is a hold
    assert ratios[1] is None and ratios[0] == pytest.approx(1.0, abs=1e-6) and ratios[2] == pytest.approx(1.0, abs=1e-6)


def test_a_series_filled_with_one_value_lists_as_tolist_does():
    from rotblend_addon.blender.compare import _as_list
    for v in (np.zeros(5), np.full(4, 2.5), np.array([0.0, -0.0, 0.0]), np.array([-0.0, -0.0]), np.array([1.0, 2.0]),
              np.array(["linear"] * 3), np.array(["linear", "curve"]), np.zeros(0),
              np.array([None, 1.0], dtype=object)):
        got = _as_list(v)
        assert json.dumps(got) == json.dumps(v.tolist()) and [type(x) for x in got] == [type(x) for x in v.tolist()]


def test_a_corner_the_animator_keyed_linear_is_no_roughness():
    # LINEAR quaternion keys about 70 degrees apart: the rebake turns from one great arc to the next at
    # constant speed, a sharper corner than Blender's nlerp, which slows next to each key (the speed
    # swing a bake mends); BEZIER keys have no corner to keep, and a sharper one there is rougher
    from rotblend_addon import native
    from rotblend_addon.blender import compare, plan, targets
    from rotblend_addon.core.options import BakeOptions
    q = [Quaternion((0, 0, 1), math.radians(a)) @ Quaternion((1, 0, 0), math.radians(b))
         for a, b in ((0, 0), (70, 20), (140, -10), (210, 30))]
    for n in range(1, 4):  # the short way between keys: no long way for Blender to spin
        q[n] = q[n] if q[n].dot(q[n - 1]) >= 0 else -q[n]
    frames = [1.0, 11.0, 21.0, 31.0]
    scenes.keyed_object("linear", "QUATERNION", frames, q, interpolation="LINEAR", location=False)
    scenes.keyed_object("bezier", "QUATERNION", frames, q, interpolation="BEZIER", location=False)
    rb, options = native.load(), BakeOptions()
    plans = plan.prepare(rb, targets.from_names(["linear", "bezier"]), options, {"skipped": [], "actions": {}})
    _, pending = compare.analyse(rb, plans, options)
    for p, m in zip(plans, pending.result()):
        name = p.target.as_dict()["object"]
        inner = np.asarray(m["corners_rebaked"])[1:-1], np.asarray(m["corners_blender"])[1:-1]
        if name == "linear":
            factor, margin = compare.ROUGHER
            assert (inner[0] > factor * inner[1] + margin).all()  # sharper than Blender's, and keyed
            assert compare.keyed_corners(p).tolist() == [False, True, True, False]
            assert compare.rougher(p, m)[0] == []
        else:
            assert not compare.keyed_corners(p).any()
            sharper = dict(m, corners_rebaked=np.asarray(m["corners_rebaked"]) * 0 + 2 * inner[1].max() + 1)
            assert compare.rougher(p, sharper)[0] == frames  # every key, the ends too (0 at each for Blender)


def test_over_a_longer_way_the_bar_is_blenders_acceleration_scaled_by_the_ratio():
    # multi-axis BEZIER keys: the rebake's great arcs are shorter or longer than Blender's bulging path
    from rotblend_addon import native
    from rotblend_addon.blender import compare, plan, targets
    from rotblend_addon.core.options import BakeOptions
    frames, quats = scenes.key_rotations()
    scenes.keyed_object("large", "QUATERNION", frames, quats, "BEZIER", location=False)
    rb, options = native.load(), BakeOptions()
    plans = plan.prepare(rb, targets.from_names(["large"]), options, {"skipped": [], "actions": {}})
    _, pending = compare.analyse(rb, plans, options)
    p, m = plans[0], pending.result()[0]
    # each segment's way, against the sum of the angles between the samples inside it (numpy)
    for who, quats_at in (("blender", p.blender_quats), ("rebaked", rebake_of(rb, p, options))):
        u = quats_at / np.linalg.norm(quats_at, axis=1, keepdims=True)  # Blender's raw channels are not unit
        turn = np.degrees(2 * np.arccos(np.clip(np.abs(np.sum(u[1:] * u[:-1], axis=1)), 0, 1)))
        seg = np.searchsorted(p.key_frames, p.samples[:-1], side="right") - 1
        want = np.bincount(seg, turn, minlength=len(frames) - 1)
        assert m[f"speed_{who}"]["segment_way"] == pytest.approx(want, rel=1e-6, abs=1e-6)
    ratio = compare.way_ratios(m)
    assert (ratio != 1).any()
    changed = ~np.asarray(p.as_blender, bool)
    accel = m["speed_blender"]["segment_acceleration"]
    factor, margin = compare.ROUGHER
    # the same easing on each way: Blender's acceleration times the ratio where it is longer, 4% over
    scaled = dict(m, speed_rebaked=dict(m["speed_rebaked"], segment_acceleration=np.maximum(ratio, 1) * accel * 1.04))
    assert compare.rougher(p, scaled)[1] == []
    beyond = dict(m, speed_rebaked=dict(m["speed_rebaked"],
                                        segment_acceleration=np.maximum(ratio, 1) * accel * factor + 2 * margin))
    assert compare.rougher(p, beyond)[1] == p.key_frames[:-1][changed].tolist()
    # measured against Blender's own acceleration alone (no way ratio), the longer ways are rougher
    longer = changed & (ratio > 1.1)
    assert longer.any()
    unscaled = dict(scaled, speed_blender=dict(m["speed_blender"], segment_way=m["speed_rebaked"]["segment_way"]))
    assert set(p.key_frames[:-1][longer]) <= set(compare.rougher(p, unscaled)[1])


def rebake_of(rb, p, options):
    from rotblend_addon.blender import rebake
    return rebake.resample(rb, [p], options)[0]
