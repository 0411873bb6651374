"""Writing baked keys into an F-curve in bulk (keyframe_points.add + foreach_set), LINEAR."""
import numpy as np

LINEAR = 1  # index of 'LINEAR' in the keyframe interpolation enum (CONSTANT, LINEAR, BEZIER, ...)


def replace_keys(fcurve, frames, values, start, end):
    """Replaces the keys of fcurve in [start, end] by (frames, values); keys outside stay as they were."""
    kps = fcurve.keyframe_points
    old = np.empty(2 * len(kps))
    kps.foreach_get("co", old)
    inside = (old[0::2] >= start - 1e-6) & (old[0::2] <= end + 1e-6)
    if inside.all():
        kps.clear()
    else:
        for i in np.flatnonzero(inside)[::-1]:
            kps.remove(kps[int(i)], fast=True)
    kept = len(kps)
    kept_co = np.empty(2 * kept)
    kept_interp = np.empty(kept, dtype=np.int32)
    kps.foreach_get("co", kept_co)
    kps.foreach_get("interpolation", kept_interp)
    new_co = np.empty(2 * len(frames))
    new_co[0::2], new_co[1::2] = frames, values
    kps.add(len(frames))
    co = np.concatenate([kept_co, new_co])
    kps.foreach_set("co", co)
    kps.foreach_set("handle_left", co)
    kps.foreach_set("handle_right", co)
    kps.foreach_set("interpolation", np.concatenate([kept_interp, np.full(len(frames), LINEAR, np.int32)]))
    fcurve.update()
