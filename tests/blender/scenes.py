"""Small rigs keyed the way an animator would (keyframe_insert), for the tests."""
import math

import bpy
from mathutils import Euler, Quaternion

import channels

EULER_MODES = ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")
MODES = EULER_MODES + ("QUATERNION", "AXIS_ANGLE")
PROP = {"QUATERNION": "rotation_quaternion", "AXIS_ANGLE": "rotation_axis_angle"}


def key_rotations():
    """Large-angle keys (90-160 degrees apart) at uneven frames, as quaternions."""
    frames = [1.0, 9.0, 13.0, 30.0, 36.0]
    axes = [(0, 0, 1), (1, 0.3, 0), (0.2, 1, 0.5), (1, 1, 1), (0, 0.4, 1)]
    angles = [0.0, 1.9, 2.6, 1.2, 2.8]
    q = [Quaternion()]
    for ax, a in zip(axes[1:], angles[1:]):
        q.append(q[-1] @ Quaternion(ax, a))
    return frames, q


def set_rotation(holder, mode, q, prev=None):
    holder.rotation_mode = mode
    if mode == "QUATERNION":
        holder.rotation_quaternion = q
    elif mode == "AXIS_ANGLE":
        axis, angle = q.to_axis_angle()
        holder.rotation_axis_angle = (angle, *axis)
    else:
        holder.rotation_euler = q.to_euler(mode, prev) if prev is not None else q.to_euler(mode)


def key(holder, mode, frames, quats, interpolation="LINEAR", group=None):
    """Keys the rotation channels of mode at frames; Euler keys continuous, as Blender's UI makes them."""
    prev = None
    for f, q in zip(frames, quats):
        set_rotation(holder, mode, q, prev)
        if mode in EULER_MODES:
            prev = holder.rotation_euler.copy()
        holder.keyframe_insert(PROP.get(mode, "rotation_euler"), frame=f, group=group or "")
    ad = holder.id_data.animation_data
    for fc in channels.of(ad.action):
        for kp in fc.keyframe_points:
            kp.interpolation = interpolation


def keyed(name, mode, keys, interpolation="BEZIER", easing="AUTO", holder=None, index=-1):
    """An object (or the given pose bone) keyed in `mode` with (frame, channel values) keys (only
    channel `index` where given)."""
    if holder is None:
        holder = bpy.data.objects.new(name, None)
        bpy.context.scene.collection.objects.link(holder)
    holder.rotation_mode = mode
    prop = PROP.get(mode, "rotation_euler")
    for f, v in keys:
        setattr(holder, prop, v)
        holder.keyframe_insert(prop, index=index, frame=f, group=getattr(holder, "name", ""))
    for fc in channels.of(holder.id_data):
        if fc.data_path.endswith(prop):
            for kp in fc.keyframe_points:
                kp.interpolation, kp.easing = interpolation, easing
    return holder


def keyed_object(name, mode, frames, quats, interpolation="LINEAR", location=True):
    ob = bpy.data.objects.new(name, None)
    bpy.context.scene.collection.objects.link(ob)
    key(ob, mode, frames, quats, interpolation)
    if location:
        for f in frames:
            ob.location = (f, -f, 0.5 * f)
            ob.keyframe_insert("location", frame=f)
            ob.scale = (1 + 0.01 * f,) * 3
            ob.keyframe_insert("scale", frame=f)
    return ob


def armature(name, bone_modes, frames, quats, interpolation="LINEAR"):
    """An armature with one bone per mode, each keyed with quats (turned a little per bone)."""
    arm = bpy.data.armatures.new(name)
    ob = bpy.data.objects.new(name, arm)
    bpy.context.scene.collection.objects.link(ob)
    bpy.context.view_layer.objects.active = ob
    bpy.ops.object.mode_set(mode="EDIT")
    for n, mode in enumerate(bone_modes):
        b = arm.edit_bones.new(f"bone_{mode}")
        b.head, b.tail = (n, 0, 0), (n, 0, 1)
    bpy.ops.object.mode_set(mode="OBJECT")
    for n, mode in enumerate(bone_modes):
        pb = ob.pose.bones[f"bone_{mode}"]
        twist = Quaternion((0, 1, 0), 0.1 * n)
        key(pb, mode, frames, [twist @ q for q in quats], interpolation, group=pb.name)
        pb.location = (0, 0.1 * n, 0)
        pb.keyframe_insert("location", frame=frames[0], group=pb.name)
    return ob


def holder_quaternion(holder):
    """The rotation Blender shows (matrix_basis), as a quaternion."""
    return holder.matrix_basis.to_quaternion()


def angle(a, b):
    """Rotation angle between two quaternions (q ~ -q), in double precision: mathutils works in float32,
    and its acos-based angles are too coarse near 0 for these tests."""
    import numpy as np
    a, b = np.array(tuple(a), float), np.array(tuple(b), float)
    a, b = a / np.linalg.norm(a), b / np.linalg.norm(b)
    if a @ b < 0:
        b = -b
    return 4.0 * np.arctan2(np.linalg.norm(a - b), np.linalg.norm(a + b))


def playback(holders, frames):
    """What Blender shows for each holder at each frame (sub-frames too): (len(frames), 4) w x y z per
    holder, in holders' order."""
    import numpy as np
    out = [[] for _ in holders]
    for f in frames:
        whole = math.floor(f)
        bpy.context.scene.frame_set(int(whole), subframe=f - whole)
        for n, h in enumerate(holders):
            out[n].append(tuple(holder_quaternion(h)))
    return [np.array(o) for o in out]


def path_turns(quats, at_keys):
    """The oracle for a segment's turn: the rotation vector from each key along a densely sampled path
    (quats (P, 4) w x y z, key k at index at_keys[k]), followed continuously (of the rotation vectors
    of one rotation, the one nearest the previous), in scipy. (K-1, 3)."""
    import numpy as np
    from scipy.spatial.transform import Rotation
    r = Rotation.from_quat(np.asarray(quats)[:, [1, 2, 3, 0]])
    turns = []
    for a, b in zip(at_keys[:-1], at_keys[1:]):
        prev = np.zeros(3)
        for v in (r[a].inv() * r[a + 1:b + 1]).as_rotvec():
            angle = np.linalg.norm(v)
            if angle < 1e-12:
                v = 2 * np.pi * round(np.linalg.norm(prev) / (2 * np.pi)) * prev / max(np.linalg.norm(prev), 1e-300)
            else:
                axis = v / angle
                v = (angle + 2 * np.pi * round((axis @ prev - angle) / (2 * np.pi))) * axis
            prev = v
        turns.append(prev)
    return np.array(turns)


def along_turns(key_quats, turns, frames, key_frames):
    """The constant-speed great arcs key k -> key k+1 along turns[k], at frames: (len(frames), 4)."""
    import numpy as np
    from scipy.spatial.transform import Rotation
    keys = Rotation.from_quat(np.asarray(key_quats)[:, [1, 2, 3, 0]])
    out = []
    for f in frames:
        k = min(int(np.searchsorted(key_frames, f, side="right")) - 1, len(key_frames) - 2)
        u = (f - key_frames[k]) / (key_frames[k + 1] - key_frames[k])
        out.append((keys[k] * Rotation.from_rotvec(u * turns[k])).as_quat()[[3, 0, 1, 2]])
    return np.array(out)


def snapshot(action):
    """Every key of every F-curve, for bit-for-bit comparisons."""
    out = {}
    for fc in channels.of(action):
        out[(fc.data_path, fc.array_index)] = [
            tuple(float.hex(v) for v in (*kp.co, *kp.handle_left, *kp.handle_right)) + (kp.interpolation,)
            for kp in fc.keyframe_points]
    return out


def select_only(*obs):
    for o in bpy.context.scene.objects:
        o.select_set(o in obs)
    if obs:
        bpy.context.view_layer.objects.active = obs[0]


def deg(x):
    return math.degrees(x)


__all__ = ["Euler", "Quaternion"]


def hand_keyed_scene(objects=5, keys=11, seed=7):
    """Objects each with `keys` Bezier keys 10 to 30 frames apart, turning by 40 to 150 degrees between
    keys about random axes; alternately Euler XYZ and quaternion (the benchmarks' hand-keyed scene:
    its Euler curves pass through Y = 90 degrees where rotblend's path passes beside)."""
    import numpy as np
    rng = np.random.default_rng(seed)
    obs = []
    for n in range(objects):
        ob = bpy.data.objects.new(f"hand_{n}", None)
        bpy.context.scene.collection.objects.link(ob)
        ob.rotation_mode = "XYZ" if n % 2 == 0 else "QUATERNION"
        frame, q = 1.0, Quaternion()
        for _ in range(keys):
            if ob.rotation_mode == "QUATERNION":
                ob.rotation_quaternion = q
                ob.keyframe_insert("rotation_quaternion", frame=frame)
            else:
                ob.rotation_euler = q.to_euler("XYZ", ob.rotation_euler)
                ob.keyframe_insert("rotation_euler", frame=frame)
            axis = rng.normal(size=3)
            q = Quaternion(axis / np.linalg.norm(axis), math.radians(rng.uniform(40, 150))) @ q
            frame += float(rng.integers(10, 31))
        obs.append(ob)
    return obs
