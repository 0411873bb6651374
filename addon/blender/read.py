"""Reading a target's rotation keys: which frames are keyed, and Blender's own value of the
rotation channels there, as arrays."""
import numpy as np

from . import fcurves
from .targets import CHANNELS


def rotation_curves(target, action, anim_data, prop=None):
    """(property, [F-curve or None per channel]) of the channels the target's rotation mode uses."""
    prop, n = (prop, 4 if prop != "rotation_euler" else 3) if prop else CHANNELS[target.rotation_mode]
    path = target.data_path(prop)
    return prop, [fcurves.find(action, anim_data, path, i) for i in range(n)]


def key_frames(fcurve):
    co = np.empty(2 * len(fcurve.keyframe_points))
    fcurve.keyframe_points.foreach_get("co", co)
    return co[0::2]


def values_at(target, prop, curves, frames):
    """(len(frames), channels) values as Blender evaluates them; a channel with no F-curve keeps the
    property's own value."""
    static = list(getattr(target.holder, prop))
    out = np.empty((len(frames), len(curves)))
    for c, fc in enumerate(curves):
        out[:, c] = [fc.evaluate(f) for f in frames] if fc is not None else static[c]
    return out


def interpolations(fcurve):
    codes = np.empty(len(fcurve.keyframe_points), dtype=np.int32)
    fcurve.keyframe_points.foreach_get("interpolation", codes)
    return codes
