"""Which of a plan's points a smoothing bake filters and which it keeps (rotblend.smooth's `between`
and `keep`). bpy-free: arrays in, arrays out.

The filter runs over the steps: origin + n * step through the range, a key within KEY_GAP of a step
standing in for it (the sample there is the key: with_keys leaves no sample that near a key). Every
other point lies between the steps: a key off the step, a point where the played curve is checked.
What the animator set stays: every point of a kept segment (a step, a hold, one whose channels
disagree, one reaching out of the range) and the key it leads to, but a step's (the next segment
starts there), the range's first and last key, and whatever lies outside the range."""
import numpy as np

from .frames import member
from .segments import KEY_GAP, segment_of


def points(samples, fine, origin, step, key_frames, keep, steps, span):
    """(between, kept), each (len(samples),) bool, for the samples of a plan (fine: its points between
    the samples, or None), its steps' origin and step, its key frames, its segments' keep and which
    are steps (CONSTANT: the key ending a kept segment is kept, as its playback leads to it, but for a
    step's, which is the next segment's), and its span (the first and last key inside the range)."""
    n = np.round((samples - origin) / step)
    off = np.abs(samples - origin - n * step)
    on = off < KEY_GAP + 1e-9
    if fine is not None:
        on &= ~fine
    # of two points standing in for one step, the nearer
    idx = np.flatnonzero(on)
    order = np.lexsort((off[idx], n[idx]))
    first = np.r_[True, n[idx][order][1:] != n[idx][order][:-1]]
    between = np.ones(len(samples), bool)
    between[idx[order][first]] = False
    kept_segment = np.r_[True, np.asarray(keep, bool), True]  # before the first key, after the last: kept
    seg = segment_of(key_frames, samples)
    at_key = member(samples, key_frames)
    k = np.clip(np.searchsorted(key_frames, samples), 0, len(key_frames) - 1)
    ends = np.r_[True, np.asarray(keep, bool) & ~np.asarray(steps, bool), True]
    kept = kept_segment[seg + 1] | (at_key & ends[k])  # at a key: the kept segment ending there too
    a, b = span
    kept |= (samples <= key_frames[a] + 1e-9) | (samples >= key_frames[b] - 1e-9)
    return between, kept
