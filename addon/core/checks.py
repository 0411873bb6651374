"""Checks of key values before anything is baked: each problem names the target, channel and frame."""
import numpy as np


class Refusal(Exception):
    """A bake that must not happen; nothing has been changed. The message says what and where. Raised
    for one target, it refuses that target alone: the others are baked (plan.prepare, bake.bake)."""


class OverBudget(Refusal):
    """The bake as a whole would pass its sample budget: refused as a whole, whichever target passes it."""


class Kept(Exception):
    """A target with nothing a bake could mend (one rotation key: a hold), kept as Blender plays it;
    the message says why, for the report's notes."""


# what the native core takes as rotation channel values (radians, quaternion or axis-angle units)
LARGEST_VALUE = 1e6


def check_key_values(target_name, data_path, frames, values, is_quaternion):
    """values: (K, channels) as read at the key frames."""
    bad = ~np.isfinite(values)
    if bad.any():
        k, c = np.argwhere(bad)[0]
        raise Refusal(f"{target_name}: {data_path}[{c}] is {values[k, c]} at frame {frames[k]:g}: not a finite number")
    huge = np.abs(values) > LARGEST_VALUE
    if huge.any():
        k, c = np.argwhere(huge)[0]
        raise Refusal(f"{target_name}: {data_path}[{c}] is {values[k, c]:g} at frame {frames[k]:g}: beyond "
                      f"{LARGEST_VALUE:g}, no rotation survives the arithmetic")
    if is_quaternion:
        zero = ~(np.sum(values * values, axis=1) > 0)
        if zero.any():
            k = int(np.flatnonzero(zero)[0])
            raise Refusal(f"{target_name}: {data_path} is the zero quaternion (0, 0, 0, 0) at frame {frames[k]:g}: "
                          "not a rotation")
