"""Smoothing bakes (--smooth, --smooth-sigma) in Blender: captured motion keyed every frame with
jitter, as Euler angles near gimbal lock and as quaternions stored with either sign, baked smooth and
played back by Blender (frame_set, then the matrix, at 1/16 frames): closer to the clean motion than
the channels filtered one by one, the hold, the step and the range's ends exact, and the keys played
within the bound between the frames."""
import json
import math

import bpy
import numpy as np
import pytest
from mathutils import Quaternion
from scipy.signal import butter, filtfilt
from scipy.spatial.transform import Rotation, Slerp

import channels
import scenes
from rotblend_addon.blender import bake, compare, targets
from rotblend_addon.core.options import BakeOptions, OptionError

FPS = 120
FRAMES = np.arange(1.0, 241.0)
HOLD = (100, 112)  # frames of one rotation, keyed every frame
STEP = (160, 170)  # a CONSTANT key at 160, the next key at 170
INSIDE = slice(STEP[1] + 10, 230)  # frames of the run after the step, the smoothing blended in (at 10 frames)


def clean_motion():
    """(frames, Rotation): a joint swinging through large angles, its X (the middle angle of ZXY)
    passing within 10 degrees of 90."""
    t = FRAMES
    e = np.c_[0.6 * np.sin(t / 17), np.radians(80) * np.sin(t / 29) + 0.3, 0.8 * np.cos(t / 23)]
    r = Rotation.from_euler("ZXY", e)
    hold = (t >= HOLD[0]) & (t <= HOLD[1])
    r = Rotation.from_quat(np.where(hold[:, None], r[np.flatnonzero(hold)[0]].as_quat(), r.as_quat()))
    return r


def captured(seed=3, noise_deg=2.0):
    """The clean motion with white jitter of noise_deg RMS, but on the hold and the step."""
    rng = np.random.default_rng(seed)
    clean = clean_motion()
    jitter = Rotation.from_rotvec(rng.normal(scale=math.radians(noise_deg) / math.sqrt(3), size=(len(FRAMES), 3)))
    still = ((FRAMES >= HOLD[0]) & (FRAMES <= HOLD[1])) | ((FRAMES >= STEP[0]) & (FRAMES < STEP[1]))
    noisy = clean * jitter
    return clean, Rotation.from_quat(np.where(still[:, None], clean.as_quat(), noisy.as_quat()))


def keyed(name, mode, rotations, seed=5):
    """An object keyed every frame (LINEAR) with the rotations but between the step's keys, which
    are a CONSTANT key at its start and the next at its end; quaternions stored with random signs."""
    bpy.context.scene.render.fps = FPS
    ob = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(ob)
    keep = (FRAMES <= STEP[0]) | (FRAMES >= STEP[1])
    q = rotations.as_quat()[:, [3, 0, 1, 2]]
    if mode == "QUATERNION":
        q[np.random.default_rng(seed).random(len(q)) < 0.2] *= -1
    prev = None
    ob.rotation_mode = mode
    for f, x in zip(FRAMES[keep], q[keep]):
        if mode == "QUATERNION":
            ob.rotation_quaternion = Quaternion(x)
            ob.keyframe_insert("rotation_quaternion", frame=f)
        else:
            ob.rotation_euler = Quaternion(x).to_euler(mode, prev) if prev else Quaternion(x).to_euler(mode)
            prev = ob.rotation_euler.copy()
            ob.keyframe_insert("rotation_euler", frame=f)
    for fc in channels.of(ob.animation_data.action):
        for kp in fc.keyframe_points:
            kp.interpolation = "CONSTANT" if kp.co.x == STEP[0] else "LINEAR"
    return ob


def played(ob, frames):
    return Rotation.from_quat(scenes.playback([ob], frames)[0][:, [1, 2, 3, 0]])


def degrees_between(a, b):
    return np.degrees((a.inv() * b).magnitude())


def rms(x):
    return float(np.sqrt(np.mean(np.square(x))))


def euler_channels_filtered(noisy, cutoff):
    """The ZXY Euler channels, continuous as Blender keys them, each filtered on its own (what a
    channel-by-channel filter does), outside the hold and the step."""
    e = np.unwrap(noisy.as_euler("ZXY"), axis=0)
    b, a = butter(4, cutoff / (FPS / 2))
    run = slice(STEP[1] - 1, None)  # after the step to the end
    f = e.copy()
    f[run] = np.column_stack([filtfilt(b, a, e[run, c]) for c in range(3)])
    return Rotation.from_euler("ZXY", f)


@pytest.mark.parametrize("mode", ["ZXY", "QUATERNION"])
def test_a_smoothing_bake_plays_closer_to_the_clean_motion_and_keeps_what_was_set(native, mode):
    clean, noisy = captured()
    ob = keyed("mocap", mode, noisy)
    before = played(ob, FRAMES)
    source = ob.animation_data.action
    report = bake.bake(native, [targets.Target(ob)], BakeOptions(smooth=6.0))
    assert ob.animation_data.action != source  # a copy: the source keys stay
    after = played(ob, FRAMES)
    moving = INSIDE
    assert rms(degrees_between(after, clean)[moving]) < 0.4 * rms(degrees_between(before, clean)[moving])
    if mode == "ZXY":  # near gimbal lock, the Euler channels filtered one by one stray further
        channel = euler_channels_filtered(noisy, 6.0)
        assert rms(degrees_between(after, clean)[moving]) < 0.7 * rms(degrees_between(channel, clean)[moving])
    # the hold, the step and the range's ends play as before, at sub-frames too
    for a, b in (HOLD, (STEP[0], STEP[1] - 1 / 16), (1, 1), (240, 240)):
        at = np.arange(a, b + 1e-9, 1 / 16)
        assert degrees_between(played(ob, at), Rotation.from_quat(np.repeat(before[int(a) - 1].as_quat()[None], len(at),
                                                                            0))).max() < 1e-4
    kps = [kp for fc in channels.of(ob.animation_data.action) for kp in fc.keyframe_points if kp.co.x == STEP[0]]
    assert kps and all(kp.interpolation == "CONSTANT" for kp in kps)
    t = report["targets"][0]
    assert t["smoothed"]["jitter_rebaked"] < 0.3 * t["smoothed"]["jitter_blender"]
    assert 0.5 < t["smoothed"]["rms_deg"] < 3.0
    assert report["totals"]["subframe"]["max_angle_deg"] <= 0.01  # between the frames: the keys play the curve
    # Blender's own playback of the keys written, every 1/16 frame: on the great arc between the frames
    # around it to within what a smooth curve bends in a frame (no channel swings off between them)
    fine = np.arange(STEP[1], 239, 1 / 16)
    whole = played(ob, np.arange(STEP[1], 240.0))
    u = fine - np.floor(fine)
    k = (np.floor(fine) - STEP[1]).astype(int)
    arc = Rotation.from_quat([Slerp([0, 1], whole[[i, i + 1]])([x]).as_quat()[0] for i, x in zip(k, u)])
    assert degrees_between(played(ob, fine), arc).max() < 0.05


def test_a_gaussian_with_a_tolerance_makes_cleaned_capture_a_few_editable_keys(native):
    clean, noisy = captured()
    ob = keyed("mocap", "ZXY", noisy)
    before = played(ob, FRAMES)
    report = bake.bake(native, [targets.Target(ob)], BakeOptions(smooth_sigma=3.0, tolerance=0.5))
    fit = report["totals"]["fit"]
    assert fit["keys"] < 0.3 * fit["keys_every_step"]
    assert fit["max_angle_deg"] <= 0.5
    after = played(ob, FRAMES)
    moving = INSIDE
    assert rms(degrees_between(after, clean)[moving]) < 0.5 * rms(degrees_between(before, clean)[moving])
    assert degrees_between(played(ob, np.arange(*HOLD, 0.25)), before[HOLD[0] - 1:HOLD[0]]).max() < 1e-3


def test_compare_shows_what_smoothing_takes_out_and_changes_nothing(native):
    _, noisy = captured()
    ob = keyed("mocap", "ZXY", noisy)
    snapshot = scenes.snapshot(ob.animation_data.action)
    report = compare.compare(native, [targets.Target(ob)], BakeOptions(smooth=6.0))
    m = report["targets"][0]["smoothed"]
    assert m["jitter_rebaked"] < 0.3 * m["jitter_blender"] and 0.5 < m["rms_deg"] < m["max_deg"]
    assert report["totals"]["smoothed"]["targets"] == 1
    assert scenes.snapshot(ob.animation_data.action) == snapshot


@pytest.mark.parametrize("options, message", [
    (dict(smooth=60.0), "at or above the Nyquist frequency, 60 Hz"),
    (dict(smooth=40.0, step=2.0), "Nyquist frequency, 30 Hz"),
    (dict(smooth=6.0, smooth_sigma=2.0), "not both"),
    (dict(smooth=-1.0), "smooth: must be 0"),
    (dict(smooth=6.0, smooth_order=5), "smooth_order: 1 to 4"),
])
def test_a_bad_smoothing_bakes_nothing(native, options, message):
    _, noisy = captured()
    ob = keyed("mocap", "ZXY", noisy)
    source = ob.animation_data.action
    snapshot = scenes.snapshot(source)
    with pytest.raises(OptionError, match=message):
        bake.bake(native, [targets.Target(ob)], BakeOptions(**options))
    assert ob.animation_data.action == source and scenes.snapshot(source) == snapshot
    assert len(bpy.data.actions) == 1


@pytest.mark.parametrize("props, options", [
    (dict(smooth_filter="BUTTERWORTH", smooth=8.0, smooth_order=2), dict(smooth=8.0, smooth_order=2, smooth_sigma=0.0)),
    (dict(smooth_filter="GAUSSIAN", smooth_sigma=2.5), dict(smooth=0.0, smooth_sigma=2.5)),
    (dict(smooth_filter="NONE"), dict(smooth=0.0, smooth_sigma=0.0)),
])
def test_the_panels_smooth_is_the_command_lines(props, options):
    _, noisy = captured()
    ob = keyed("mocap", "ZXY", noisy)
    scenes.select_only(ob)
    assert bpy.ops.rotblend.bake(**props) == {"FINISHED"}
    report = json.loads(bpy.data.texts["rotblend report.json"].as_string())
    assert {k: report["options"][k] for k in options} == pytest.approx(options)
    assert ("smoothed" in report["totals"]) == (props["smooth_filter"] != "NONE")
