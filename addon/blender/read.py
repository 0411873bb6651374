"""Reading a target's rotation keys: which frames are keyed, and Blender's own value of the
rotation channels there, as arrays."""
import numpy as np

from ..core import frames as frames_mod
from ..core.segments import BEZIER
from . import fcurves
from .targets import CHANNELS


def rotation_curves(target, action, user, prop=None):
    """(property, [F-curve or None per channel]) of the channels the target's rotation mode uses, in
    action as `user` plays it (fcurves.py)."""
    prop, n = (prop, 4 if prop != "rotation_euler" else 3) if prop else CHANNELS[target.rotation_mode]
    path = target.data_path(prop)
    return prop, [fcurves.find(action, user, path, i) for i in range(n)]


ENUM = np.int8  # a key's enum properties, as Blender stores them (one byte each), read and written as codes
# every per-key property, with its numbers per key and dtype; enums are read and written as codes
# (ENUM), except the handle types, which foreach_get and foreach_set do not reach in 3.4 (garbage
# read, nothing written): write.py keeps them as codes too (HANDLE_NAMES), set in bulk as Blender's
# own enum values where it takes them (4.3 does), else key by key where not the default
HANDLE_TYPES = ("handle_left_type", "handle_right_type")
KEY_PROPS = (("co", 2, float), ("handle_left", 2, float), ("handle_right", 2, float), ("interpolation", 1, ENUM),
             ("easing", 1, ENUM), ("back", 1, float), ("amplitude", 1, float), ("period", 1, float),
             ("type", 1, ENUM), ("handle_left_type", 1, ENUM), ("handle_right_type", 1, ENUM))
BULK = [p for p in KEY_PROPS if p[0] not in HANDLE_TYPES]  # those read and written in bulk


def key_array(keyframe_points, name, width=1, dtype=float):
    """A key property of every key, (N, width), in bulk. Floats pass through a float32 buffer and
    enums through bytes (ENUM), as Blender stores them: foreach_get copies a buffer of the property's
    own type directly, and any other element by element, far slower; float64 holds each
    float32 exactly."""
    n = len(keyframe_points)
    a = np.empty(n * width, dtype=np.float32 if dtype is float else dtype)
    if n:
        keyframe_points.foreach_get(name, a)
    return a.astype(dtype, copy=False).reshape(n, width)


def key_frames(fcurve):
    return key_array(fcurve.keyframe_points, "co", 2)[:, 0]


class ChannelValues:
    """Blender's own values of a target's rotation channels (curves: an F-curve or None each), at any
    frames: a curve the native model plays as Blender does (modelled_keys) is read once, in bulk, and
    evaluated natively, bit for bit Blender's; any other one frame at a time by Blender, as all are with
    native None (Blender's own evaluation alone); a channel with no F-curve keeps the property's own
    value."""

    def __init__(self, native, target, prop, curves):
        self.native, self.curves = native, curves
        self.static = list(getattr(target.holder, prop))
        self.keys = [modelled_keys(fc) if native is not None and fc is not None else None for fc in curves]

    def key_frames(self, c):
        keys = self.keys[c]
        return keys[0][:, 0].copy() if keys is not None else key_frames(self.curves[c])

    def interpolations(self, c):
        keys = self.keys[c]
        return keys[3] if keys is not None else interpolations(self.curves[c])

    def at(self, frames):
        """(len(frames), channels) values."""
        frames = np.asarray(frames, dtype=float)
        out = np.empty((len(frames), len(self.curves)))
        for c, (fc, keys) in enumerate(zip(self.curves, self.keys)):
            if keys is not None:
                try:
                    out[:, c] = self.native.evaluate_fcurve(*keys, frames, fc.extrapolation)
                    continue
                except ValueError:  # beyond the model (values past 1e30, its arithmetic overflowing):
                    self.keys[c] = None  # Blender's own evaluation, from here on
            out[:, c] = [fc.evaluate(f) for f in frames] if fc is not None else self.static[c]
        return out

    def also(self, have, have_values, wanted):
        """(frames, values): along the union of the sorted frames `have`, whose values are given, and
        `wanted`, read at the new ones only (each frame's value is its own: the same as reading all)."""
        new = frames_mod.union(wanted)
        new = new[~frames_mod.member(new, have)]
        if not len(new):
            return have, have_values
        where = np.searchsorted(have, new)  # the few new frames go in among the many
        return np.insert(have, where, new), np.insert(have_values, where, self.at(new), axis=0)


def values_at(native, target, prop, curves, frames):
    """ChannelValues at frames, read once."""
    return ChannelValues(native, target, prop, curves).at(frames)


def modelled_keys(fcurve):
    """(co, handle_left, handle_right, interpolation) arrays of an F-curve that rotblend.evaluate_fcurve
    plays as Blender does: CONSTANT, LINEAR and BEZIER keys, constant or linear extrapolation, no
    modifiers; None for any other (easing, modifiers, no keys). Without a BEZIER key the handles are
    not read (nothing plays them: co stands in)."""
    n = len(fcurve.keyframe_points)
    if n == 0 or len(fcurve.modifiers) or fcurve.extrapolation not in ("CONSTANT", "LINEAR"):
        return None
    codes = interpolations(fcurve)
    if not ((codes >= 0) & (codes <= BEZIER)).all():
        return None
    arrays = [key_array(fcurve.keyframe_points, name, 2)
              for name in (("co", "handle_left", "handle_right") if (codes == BEZIER).any() else ("co",))]
    co, left, right = arrays if len(arrays) == 3 else arrays * 3
    return co, left, right, codes


def interpolations(fcurve):
    return key_array(fcurve.keyframe_points, "interpolation", 1, ENUM)[:, 0]


def baked_modifiers(fcurve):
    """The F-curve's modifiers a bake must bake through (all but Cycles, which a baked curve keeps)."""
    return [m for m in fcurve.modifiers if m.type != "CYCLES"] if fcurve is not None else []


def muted(fcurve):
    """Blender does not play a muted F-curve, nor one in a muted group: the property keeps its value."""
    return fcurve.mute or (fcurve.group is not None and fcurve.group.mute)


def strips(anim_data, every=False):
    """[(track, strip)] of the action strips Blender plays beneath the active action: in tracks that are
    not muted (the solo tracks alone where one is), not muted themselves, meta strips opened. every:
    all of them, played or not."""
    if anim_data is None or not (anim_data.use_nla or every):
        return []
    tracks = [t for t in anim_data.nla_tracks if every or not t.mute]
    if not every and any(t.is_solo for t in tracks):
        tracks = [t for t in tracks if t.is_solo]

    def open_(track, strip_list):
        for s in strip_list:
            if s.mute and not every:
                continue
            if s.type == "META":
                yield from open_(track, s.strips)
            elif s.action is not None:
                yield track, s
    return [ts for t in tracks for ts in open_(t, t.strips)]


def strip_channels(anim_data, data_path, channels):
    """{channel index: [names of the NLA tracks whose strips beneath animate it]} for the property at
    data_path."""
    out = {}
    for track, strip in strips(anim_data):
        for c in range(channels):
            fc = fcurves.find(strip.action, strip, data_path, c)
            if fc is not None and not muted(fc) and len(fc.keyframe_points):
                out.setdefault(c, []).append(track.name)
    return out


def channel_quats(native, mode, values):
    """Blender's rotation channel values (N, channels) in rotation mode `mode` as (N, 4) quaternions."""
    if mode == "QUATERNION":  # as they are, but where Blender finds no length and plays its fallback
        return native.played_quats(values)
    if mode == "AXIS_ANGLE":
        return native.axis_angles_to_quats(values)
    return native.eulers_to_quats(values, mode)
