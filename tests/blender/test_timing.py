"""The animator's timing from any handles: a default bake (--timing keys) travels each rebaked
segment as Blender travels it, the same fraction of the way done at every instant (each along its
own path) and the same speed into and out of every key, whatever the keys' handles: VECTOR, ALIGNED,
AUTO, AUTO_CLAMPED and FREE, mixed, short and long. Checked against Blender's playback (frame_set,
then the matrix) every 1/16 frame."""
import math

import numpy as np
import pytest

import channels
import scenes
from rotblend_addon.blender import bake, compare, targets
from rotblend_addon.core.options import BakeOptions

d = math.radians
TYPES = ("VECTOR", "ALIGNED", "AUTO", "AUTO_CLAMPED", "FREE")
KEYS = [(1, (0.0, 0.0, 0.0)), (20, (d(60), d(40), d(-30))), (40, (d(-20), d(90), d(50))), (52, (d(10), d(30), 0.0))]
FRAMES = np.arange(1.0, 52.001, 1 / 16)


def way_done(q):
    """The fraction of its way (the angle its path turns through) a playback has done at each frame."""
    s = np.concatenate([[0.0], np.cumsum([scenes.angle(a, b) for a, b in zip(q[:-1], q[1:])])])
    return s / s[-1]


@pytest.mark.parametrize("seed", range(6))
@pytest.mark.parametrize("length", [0.5, 4.0, 12.0])
def test_a_default_bake_keeps_the_timing_of_hand_set_handles(seed, length):
    rng = np.random.default_rng(seed)
    ob = scenes.keyed("handles", "XYZ", KEYS, "BEZIER")
    for fc in channels.of(ob):
        for kp in fc.keyframe_points:
            kp.handle_left_type, kp.handle_right_type = rng.choice(TYPES), rng.choice(TYPES)
        fc.update()
        for kp in fc.keyframe_points:  # hand-set handles, `length` frames long
            if kp.handle_left_type in ("FREE", "ALIGNED"):
                dy = rng.normal() * 0.05 * length
                kp.handle_left, kp.handle_right = (kp.co.x - length, kp.co.y - dy), (kp.co.x + length, kp.co.y + dy)
        fc.update()
    native = __import__("rotblend_addon").native.load()
    # the rebake's speed next to each key, and Blender's, 1/16 frame from it (compare: the curves
    # themselves; the bake's keys play them within 0.01 degrees, too rough for a speed over 1/16 frame)
    c = compare.compare(native, [targets.Target(ob)], BakeOptions(step=1 / 16))["targets"][0]["series"]
    at = np.searchsorted(c["frames"], [1.0, 20.0, 40.0, 52.0])
    for n in (*at[:-1], *(at[1:] - 1)):  # out of each key, into each
        assert c["speed_rebaked_deg_per_frame"][n] == pytest.approx(c["speed_blender_deg_per_frame"][n], rel=0.15,
                                                                    abs=0.05), c["frames"][n]
    before = scenes.playback([ob], FRAMES)[0]
    r = bake.bake(native, [targets.Target(ob)], BakeOptions())
    assert r["targets"][0]["segments"]["rebaked_curve"] == 3
    after = scenes.playback([ob], FRAMES)[0]
    for a, b in zip([1, 20, 40], [20, 40, 52]):
        i, j = np.searchsorted(FRAMES, a), np.searchsorted(FRAMES, b)
        assert np.abs(way_done(before[i:j + 1]) - way_done(after[i:j + 1])).max() < 0.08, (a, b)

