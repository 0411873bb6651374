"""A switch to quaternion rotation (output mode QUATERNION) that keeps what the target plays: the mode
it was keyed in is recorded, and an object's delta rotation carried over. Blender turns an object by
its delta rotation after its own (matrix_basis: delta times rotation), reading delta_rotation_euler
in an Euler mode and delta_rotation_quaternion in quaternion mode; so the switch gives
delta_rotation_quaternion the rotation delta_rotation_euler made (identity from axis-angle, whose
delta Blender does not expose), and keeps the value it replaces in a custom property. An animated
delta cannot be carried over so: the switch is refused (refuse_animated_delta)."""
import numpy as np

from ..core.checks import Refusal
from . import fcurves, read
from .targets import EULER_MODES

ORIGINAL_MODE = "rotblend_original_rotation_mode"  # the mode a quaternion bake switched from
ORIGINAL_DELTA = "rotblend_original_delta_rotation_quaternion"  # the delta_rotation_quaternion it replaced
DELTAS = ("delta_rotation_euler", "delta_rotation_quaternion")


def refuse_animated_delta(target, anim_data):
    """Raises Refusal where an object's delta rotation is animated (keyed in its action or an NLA strip's,
    or driven): the switch could not carry it over."""
    if target.bone is not None or anim_data is None:
        return
    played = [(anim_data.action, anim_data)] if anim_data.action else []
    played += [(strip.action, strip) for _, strip in read.strips(anim_data, every=True) if strip.action]
    for path in DELTAS:
        for i in range(4 if path.endswith("quaternion") else 3):
            if anim_data.drivers.find(path, index=i) or any(fcurves.find(a, u, path, i) for a, u in played):
                raise Refusal(f"{target.name}: {path}[{i}] is animated, and a switch to quaternion rotation plays "
                              "delta_rotation_quaternion in the place of delta_rotation_euler, which would change the "
                              "motion; keep the rotation mode (output mode KEEP)")


def to_quaternion(native, target, mode):
    """Switches the target from rotation mode `mode` to quaternion rotation, keeping what it plays
    (idempotent: every owner of an action, every action of a target switches alike)."""
    holder = target.holder
    holder.rotation_mode = "QUATERNION"
    holder[ORIGINAL_MODE] = mode
    if target.bone is not None:
        return
    delta = read.channel_quats(native, mode, np.array([tuple(holder.delta_rotation_euler)]))[0] \
        if mode in EULER_MODES else np.array([1.0, 0.0, 0.0, 0.0])
    if not np.allclose(tuple(holder.delta_rotation_quaternion), delta, rtol=0, atol=1e-7):
        if ORIGINAL_DELTA not in holder:
            holder[ORIGINAL_DELTA] = list(holder.delta_rotation_quaternion)
        holder.delta_rotation_quaternion = delta
