"""Writing a rebaked channel into its F-curve in bulk (foreach_get/foreach_set): keys outside the
rebaked frames stay as they were, kept segments keep their keys and handles, and rebaked segments
get LINEAR keys at the samples (a step gets one CONSTANT key)."""
import numpy as np

from ..core.segments import CONSTANT, LINEAR

# every per-key property, with its numbers per key and dtype; enums are read and written as codes,
# except the handle types, which foreach_get does not read (it returns garbage for them in 3.4)
KEY_PROPS = (("co", 2, float), ("handle_left", 2, float), ("handle_right", 2, float), ("interpolation", 1, np.int32),
             ("easing", 1, np.int32), ("back", 1, float), ("amplitude", 1, float), ("period", 1, float),
             ("type", 1, np.int32), ("handle_left_type", 1, object), ("handle_right_type", 1, object))
BULK = [p for p in KEY_PROPS if p[2] is not object]
FREE = "FREE"  # a handle Blender leaves where it is when it recomputes automatic handles
DEFAULT_HANDLE = "AUTO_CLAMPED"  # what keyframe_points.add gives
KEEP, STEP, SAMPLES = "keep", "step", "samples"


def read_keys(fcurve):
    """{property: (N, n) array} of every key."""
    kps = fcurve.keyframe_points if fcurve is not None else ()
    out = {}
    for name, n, dtype in BULK:
        a = np.empty(len(kps) * n, dtype=dtype)
        if len(kps):
            kps.foreach_get(name, a)
        out[name] = a.reshape(len(kps), n)
    for name in ("handle_left_type", "handle_right_type"):
        out[name] = np.array([getattr(kp, name) for kp in kps], dtype=object).reshape(len(kps), 1)
    return out


def _new_keys(frames, values, interpolation, template):
    """Keys at (frames, values) with this interpolation; other properties as the template's first key
    (or Blender's defaults)."""
    n = len(frames)
    co = np.stack([frames, values], axis=1)
    keys = {"co": co, "handle_left": co.copy(), "handle_right": co.copy(),
            "interpolation": np.full((n, 1), interpolation, np.int32)}
    for name, m, dtype in BULK:
        if name not in keys:
            default = template[name][:1] if len(template[name]) else np.zeros((1, m), dtype)
            keys[name] = np.repeat(default, n, axis=0).astype(dtype)
    for name in ("handle_left_type", "handle_right_type"):
        keys[name] = np.full((n, 1), DEFAULT_HANDLE, dtype=object)
    return keys


def rebuilt_keys(old, key_frames, key_signs, modes, samples, values):
    """The channel's new keys: old keys outside [key_frames[0], key_frames[-1]] as they were; at each key
    frame its old key where a neighbouring segment is kept (its value and handles times key_signs), or
    where the curve beyond the rebaked frames still uses it (moved to the new value, handles with it),
    else a new one; inside each SAMPLES segment the samples. modes: (K-1,) KEEP, STEP or SAMPLES;
    values: the channel at `samples`, which hold every key frame. An old key next to a changed
    segment gets FREE handles, so that Blender, recomputing automatic handles from its new
    neighbours, does not move them."""
    eps = 1e-6
    frames_old = old["co"][:, 0]
    parts = [{k: v[frames_old < key_frames[0] - eps] for k, v in old.items()}]
    K = len(key_frames)
    at = np.searchsorted(samples, key_frames)
    outside = {0: bool(len(parts[0]["co"])), K - 1: bool(np.count_nonzero(frames_old > key_frames[-1] + eps))}
    for k in range(K):
        before = modes[k - 1] if k else None
        after = modes[k] if k < K - 1 else None
        match = np.flatnonzero(np.abs(frames_old - key_frames[k]) < eps)
        if len(match) and (KEEP in (before, after) or outside.get(k, False)):
            key = {n: v[match[:1]].copy() for n, v in old.items()}
            shift = 0.0 if KEEP in (before, after) else values[at[k]] - key["co"][0, 1]
            for n in ("co", "handle_left", "handle_right"):
                key[n][:, 1] = key[n][:, 1] * key_signs[k] + shift
            if before in (STEP, SAMPLES) or after in (STEP, SAMPLES):
                key["handle_left_type"][:] = FREE
                key["handle_right_type"][:] = FREE
            if after in (STEP, SAMPLES):
                key["interpolation"][:] = CONSTANT if after == STEP else LINEAR
        else:
            key = _new_keys(key_frames[k:k + 1], values[at[k]:at[k] + 1], CONSTANT if after == STEP else LINEAR, old)
        parts.append(key)
        if after == SAMPLES:
            inner = slice(at[k] + 1, at[k + 1])
            parts.append(_new_keys(samples[inner], values[inner], LINEAR, old))
    parts.append({k: v[frames_old > key_frames[-1] + eps] for k, v in old.items()})
    return {n: np.concatenate([p[n] for p in parts]) for n, _, _ in KEY_PROPS}


def write_keys(fcurve, keys):
    """Replaces every key of fcurve by keys ({property: (N, n) array})."""
    kps = fcurve.keyframe_points
    kps.clear()
    kps.add(len(keys["co"]))
    for name, _, _ in BULK:
        kps.foreach_set(name, np.ascontiguousarray(keys[name]).ravel())
    for name in ("handle_left_type", "handle_right_type"):
        for i in np.flatnonzero(keys[name][:, 0] != DEFAULT_HANDLE):
            setattr(kps[int(i)], name, keys[name][i, 0])
    for name in ("handle_left", "handle_right"):  # again: setting a handle type may have moved them
        kps.foreach_set(name, np.ascontiguousarray(keys[name]).ravel())
    fcurve.update()
    return len(keys["co"])
