"""Key times and sample frames, as arrays: which keys a frame range bakes, and where the samples fall."""
import numpy as np


def union(*arrays):
    """The sorted union of arrays, as np.union1d; sorted ones merge in linear time rather than sort
    (np.union1d's sort, per target and channel, adds up on a large rig)."""
    flat = [np.ravel(a) for a in arrays]
    if len(flat) > 1 and all(len(a) == len(flat[0]) and np.array_equal(a, flat[0]) for a in flat[1:]) and \
            (np.diff(flat[0]) > 0).all():  # the same sorted frames each (channels keyed together): no merge
        return flat[0].copy()
    out = np.concatenate(flat) if arrays else np.empty(0)
    out.sort(kind="stable")  # timsort: sorted runs merge in linear time
    return out[np.concatenate([[True], out[1:] != out[:-1]])] if len(out) else out


def member(frames, of):
    """(len(frames),) bool: which frames are among the sorted frames `of` (as np.isin, by search)."""
    frames = np.asarray(frames, float)
    if not len(of):
        return np.zeros(len(frames), bool)
    if len(of) == len(frames) and np.array_equal(of, frames):  # keys on every sample: no search
        return np.ones(len(frames), bool)
    i = np.minimum(np.searchsorted(of, frames), len(of) - 1)
    return of[i] == frames


def merged(frames, values, more, more_values, apart=1e-9):
    """The sorted frames and `more` (sorted) as one, with their rows of values, but for those of `more`
    within `apart` of one of `frames` (the same frame by other arithmetic)."""
    if not len(more):
        return frames, values
    i = np.clip(np.searchsorted(frames, more), 1, len(frames) - 1) if len(frames) > 1 else np.zeros(len(more), int)
    near = np.minimum(np.abs(frames[i] - more), np.abs(frames[np.maximum(i - 1, 0)] - more)) <= apart
    more, more_values = more[~near], more_values[~near]
    where = np.searchsorted(frames, more)
    return np.insert(frames, where, more), np.insert(values, where, more_values, axis=0)


def search(of, frames, shift, side="left"):
    """np.searchsorted(of, frames + shift, side), without the search where frames are the sorted `of`
    itself, more than |shift| apart (keys on every frame): there each frame's own index (the next one
    where shift > 0, or is 0 on the right side), as the search finds."""
    if len(of) == len(frames) and np.array_equal(of, frames) and (np.diff(of) > abs(shift)).all():
        return np.arange(len(of)) + int(shift > 0 or (shift == 0 and side == "right"))
    return np.searchsorted(of, frames + shift, side=side)


def union_of_key_frames(per_channel):
    """Sorted union of the key frames of several channels."""
    return union(*(np.asarray(f, float) for f in per_channel))


def in_range(frames, start=None, end=None):
    """The keys a bake over [start, end] plans with, and which of their segments it may change: the
    keys inside the range and one more on each side, whose segments stay as Blender plays them (the
    keys beyond give the curve its shape at the range's first and last key, and the rebake meets
    Blender's playback there). Returns (frames, inside (K-1,) bool, (first, last) index of the keys
    inside, or None where none is)."""
    lo = np.searchsorted(frames, -np.inf if start is None else start - 1e-6)
    hi = np.searchsorted(frames, np.inf if end is None else end + 1e-6) - 1
    if hi < lo:
        return frames[:0], np.zeros(0, bool), None
    a, b = max(lo - 1, 0), min(hi + 1, len(frames) - 1)
    reach = frames[a:b + 1]
    k = np.arange(a, b)
    return reach, (k >= lo) & (k + 1 <= hi), (lo - a, hi - a)


def sample_count(origin, start, end, step):
    """How many samples origin + n * step fall in [start, end]: checked before they are made."""
    return max(int(np.floor((end - origin) / step + 1e-9)) - int(np.ceil((start - origin) / step - 1e-9)) + 1, 0)


def grid(origin, start, end, step):
    """origin + n * step for every n that falls in [start, end], and start and end themselves."""
    n0 = int(np.ceil((start - origin) / step - 1e-9))
    return union(origin + step * np.arange(n0, n0 + sample_count(origin, start, end, step), dtype=float),
                 [start, end])


def partial_segments(frames, span, start, end):
    """[(from, to)] the frames of the range [start, end] that lie in a segment reaching out of it (a
    bake leaves them as Blender plays them); see in_range."""
    out = []
    a, b = span
    if start is not None and a > 0 and start < frames[a] - 1e-6:
        out.append((float(start), float(frames[a])))
    if end is not None and b < len(frames) - 1 and end > frames[b] + 1e-6:
        out.append((float(frames[b]), float(end)))
    return out
