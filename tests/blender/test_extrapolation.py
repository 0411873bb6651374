"""Beyond the keys a bake plays what Blender played: constant and linear extrapolation are kept, and
the end keys keep the slope they extend with. Checked against Blender's own playback (frame_set, then
the matrix) every 1/16 frame from 20 frames before the first key to 20 after the last."""
import math

import bpy
import numpy as np
import pytest
from mathutils import Euler

import channels
import scenes
from rotblend_addon.blender import bake, targets
from rotblend_addon.core.options import BakeOptions

d = math.radians
FRAMES = np.arange(-19.0, 60.01, 1 / 16)
OUTSIDE = (FRAMES < 1) | (FRAMES > 40)
MULTI = [(1, (0.0, 0.0, 0.0)), (10, (d(70), d(40), d(-20))), (20, (d(10), d(110), d(60))),
         (30, (d(-50), d(30), d(150))), (40, (d(20), d(-40), d(90)))]  # every channel moves: a real rebake


def run(obs, **options):
    native = __import__("rotblend_addon").native.load()
    return bake.bake(native, [targets.Target(o) for o in obs], BakeOptions(**options))


def worst_deg(a, b):
    return max((math.degrees(scenes.angle(x, y)) for x, y in zip(a, b)), default=0.0)


def extrapolated(ob, how="LINEAR"):
    for fc in channels.of(ob):
        fc.extrapolation = how
    return ob


def multi_axis(name, mode, interpolation):
    if mode == "QUATERNION":
        return scenes.keyed(name, mode, [(f, Euler(v).to_quaternion()) for f, v in MULTI], interpolation)
    return scenes.keyed(name, mode, MULTI, interpolation)


@pytest.mark.parametrize("options", [{}, {"tolerance": 0.1}, {"step": 0.25}])
@pytest.mark.parametrize("interpolation", ["BEZIER", "LINEAR"])
def test_linear_extrapolation_is_kept_beyond_the_keys(interpolation, options):
    # multi-axis keys, rebaked between them: Euler and quaternion, extrapolated linearly or held;
    # one more whose X is keyed over frames 10-30 only (before 10 and after 30 it extends on its own)
    obs = [extrapolated(multi_axis("euler", "XYZ", interpolation)),
           extrapolated(multi_axis("quat", "QUATERNION", interpolation)),
           multi_axis("held", "XYZ", interpolation)]
    part = extrapolated(scenes.keyed("part", "XYZ", [(f, (0.0, v[1], v[2])) for f, v in MULTI], interpolation))
    for f, v in MULTI[1:4]:
        part.rotation_euler = v
        part.keyframe_insert("rotation_euler", index=0, frame=f)
    obs.append(extrapolated(part))
    for fc in channels.of(obs[0]):  # its handles where Blender put them, FREE: the same with either extrapolation
        for kp in fc.keyframe_points:
            kp.handle_left_type = kp.handle_right_type = "FREE"
    twin = bpy.data.objects.new("twin", None)  # the same keys, held beyond them
    bpy.context.scene.collection.objects.link(twin)
    channels.assign(twin, obs[0].animation_data.action.copy())
    extrapolated(twin, "CONSTANT")
    before = scenes.playback(obs + [twin], FRAMES)
    assert min(worst_deg(b[OUTSIDE], np.tile(b[OUTSIDE][:1], (OUTSIDE.sum(), 1))) for b in before[:2]) > 30
    r = run(obs + [twin], **options)
    assert all(t["written_channels"] > 0 for t in r["targets"])
    after = scenes.playback(obs + [twin], FRAMES)
    for ob, b, a in zip(obs + [twin], before, after):
        assert worst_deg(b[OUTSIDE], a[OUTSIDE]) < 1e-3, ob.name  # beyond the keys: as Blender played it
        assert worst_deg(b[~OUTSIDE], a[~OUTSIDE]) > 1, ob.name  # between them: rebaked
    # the end keys' new slopes change nothing between the keys: the rebake plays there as it does
    # where the curve is held beyond its keys
    assert worst_deg(before[0][~OUTSIDE], before[-1][~OUTSIDE]) < 1e-6
    assert worst_deg(after[0][~OUTSIDE], after[-1][~OUTSIDE]) < 1e-4


def test_a_quaternion_key_written_with_the_other_sign_extends_the_same_rotation():
    # the last key is stored with the other sign: Blender turns the long way into it, the rebake the
    # short way, and writes the key with the sign its samples continue on; beyond it, the same rotation
    frames, quats = [1.0, 15.0, 30.0], [Euler((0, 0, 0)).to_quaternion(), Euler((d(60), d(30), 0)).to_quaternion(),
                                        Euler((d(100), d(-20), d(70))).to_quaternion()]
    quats[2] = -quats[2]
    ob = extrapolated(scenes.keyed("flip", "QUATERNION", list(zip(frames, quats)), "LINEAR"))
    f = np.arange(-10.0, 45.01, 1 / 16)
    outside = (f < 1) | (f > 30)
    before = scenes.playback([ob], f)[0]
    r = run([ob])
    assert r["targets"][0]["compare"]["long_way_segments"] == 1
    after = scenes.playback([ob], f)[0]
    assert worst_deg(before[outside], after[outside]) < 1e-3
    assert channels.of(ob).find("rotation_quaternion", index=0).keyframe_points[-1].co.y * quats[2].w < 0


def test_a_frame_range_and_constant_extrapolation_leave_the_curve_beyond_as_it_was():
    ranged = extrapolated(multi_axis("ranged", "XYZ", "BEZIER"))
    held = multi_axis("held", "XYZ", "BEZIER")
    before = scenes.playback([ranged, held], FRAMES)
    run([ranged], frame_start=10, frame_end=30)
    run([held])
    after = scenes.playback([ranged, held], FRAMES)
    outside_range = (FRAMES <= 10) | (FRAMES >= 30)
    assert worst_deg(before[0][outside_range], after[0][outside_range]) < 1e-4
    assert worst_deg(before[1][OUTSIDE], after[1][OUTSIDE]) < 1e-6
    for fc in channels.of(held):
        assert fc.extrapolation == "CONSTANT"


def test_a_switch_to_quaternions_says_what_it_cannot_keep():
    ob = extrapolated(multi_axis("moving", "XYZ", "BEZIER"))
    still = multi_axis("still", "XYZ", "BEZIER")
    r = run([ob, still], output_mode="QUATERNION")
    notes = [n for n in r["notes"] if "extrapolate linearly" in n]
    assert len(notes) == 1 and notes[0].startswith("moving: its rotation channels extrapolate linearly")
