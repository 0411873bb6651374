"""Key times and sample frames, as arrays."""
import numpy as np


def union_of_key_frames(per_channel, start=None, end=None):
    """Sorted union of the key frames of several channels, within [start, end] where given."""
    frames = np.unique(np.concatenate([np.asarray(f, float) for f in per_channel])) if per_channel else np.empty(0)
    if start is not None:
        frames = frames[frames >= start - 1e-6]
    if end is not None:
        frames = frames[frames <= end + 1e-6]
    return frames


def sample_frames(start, end, step):
    """start, start + step, ... up to end, and end itself (so the last key is always sampled)."""
    if end <= start:
        return np.array([float(start)])
    n = int(np.floor((end - start) / step + 1e-9)) + 1
    frames = start + step * np.arange(n, dtype=float)
    if frames[-1] < end - 1e-9:
        frames = np.append(frames, float(end))
    return frames
