"""What each key segment of a target is, from its F-curves and from the native reading of Blender's
own playback, and so how the bake treats it. bpy-free: arrays in, arrays out.

The rule: the path between keys is rotblend's; the timing, the turns and the kind of each segment are
the F-curves'. A segment is
- kept (its original keys and handles stay, so it plays exactly as before) where it is a step
  (CONSTANT), a hold (no channel moves), a segment Blender already plays on the great arc of its turn
  (one axis, any easing or handles; with timing 'keys'), one whose channels disagree about its kind (`mixed`: rotblend
  cannot tell what was meant, so it changes nothing there), or one that turns a full turn or more
  while its axis drifts (no single turn vector holds it: see rotblend.read_playback);
- rebaked as a great arc at constant speed where its moving channels are LINEAR;
- rebaked on the scheme's curve where they are BEZIER or an easing mode, travelled with Blender's own
  timing for the segment (timing 'keys') or the scheme's (timing 'scheme').
"""
from enum import IntEnum

import numpy as np

from .frames import member, search, union



class Interpolation(IntEnum):
    """A key's interpolation, Blender's code as foreach_get reads it (3 and up the easings, of them
    ELASTIC named here)."""
    CONSTANT = 0
    LINEAR = 1
    BEZIER = 2
    ELASTIC = 7


class Kind(IntEnum):
    """A segment's kind, as rotblend.resample takes it."""
    CURVE = 0
    LINE = 1
    STILL = 2


CONSTANT, LINEAR, BEZIER, ELASTIC = Interpolation
CURVE, LINE, STILL = Kind


def governing(frames, channels):
    """Per channel with an F-curve, the interpolation code that governs each segment of `frames`: that
    of the channel's last key at or before the segment's start (None for a channel with none)."""
    out = []
    for ch in channels:
        if ch is None:
            out.append(None)
            continue
        kf, codes = ch
        i = np.clip(search(kf, frames, 1e-9, side="right")[:-1] - 1, 0, len(kf) - 1)
        out.append(np.asarray(codes)[i])
    return out


def curve_governed(governed, n):
    """(n,) bool: some channel's segment is BEZIER or an easing mode, whose path between the keys can
    only be known by reading it (CONSTANT and LINEAR are known from the keys). governed: governing's
    codes for the n segments."""
    out = np.zeros(n, bool)
    for code in governed:
        if code is not None:
            out |= (code != CONSTANT) & (code != LINEAR)
    return out


# a segment's kind by the bits of the kinds its moving channels say (channel_kinds): none, one, or more;
# numpy strings, picked by index, compared in C (not Python strings in an object array, far slower)
_KIND_OF_BITS = np.array(["hold", "constant", "linear", "mixed", "curve", "mixed", "mixed", "mixed"])


def channel_kinds(governed, moving):
    """Per segment, what its moving channels say, (K-1,) names: 'hold' (none moves), 'constant',
    'linear', 'curve' (BEZIER or easing), or 'mixed' where they disagree. governed: governing's codes
    per channel (None: no F-curve, it never moves); moving: (K-1, channels) bool."""
    return kind_names(kind_bits(governed, moving))


def kind_bits(governed, moving):
    """channel_kinds as one byte a segment (kind_names names them): what a plan holds, 32 times
    smaller than the names."""
    seen = np.zeros(len(moving), np.uint8)  # per segment the kinds its moving channels say: bits 1, 2, 4
    for c, code in enumerate(governed):
        if code is not None:  # CONSTANT 0, LINEAR 1, any other (BEZIER, easing) a curve
            seen |= moving[:, c].astype(np.uint8) << np.minimum(code, 2).astype(np.uint8)
    return seen


def kind_names(bits):
    return _KIND_OF_BITS[bits]


def kind_is(bits, name):
    """(K-1,) bool: the segments kind_bits says are `name` (no names made)."""
    return (_KIND_OF_BITS == name)[bits]


def moving_channels(frames, path, values):
    """(K-1, C) bool: whether each channel changes anywhere in each segment [frames[k], frames[k+1]]
    (path (P,) frames holding every key frame, values (P, C) there)."""
    if len(frames) < 2:
        return np.zeros((0, values.shape[1]), bool)
    # path is sorted: each segment's frames are one run, from its key to the next (any before the first
    # key in the first, any after the last in the last); a channel differs somewhere in the run from its
    # first value exactly where it changes between two neighbours in it
    starts = np.searchsorted(path, frames[:-1])
    starts[0] = 0
    return np.logical_or.reduceat(values[1:] != values[:-1], starts, axis=0)


def turning_channels(moving, governed, key_values):
    """(K-1, C) bool: the channels each segment turns, as keyed: those moving_channels says move, but
    for a channel whose ELASTIC easing runs between two equal keys. Blender's elastic amplitude is an
    absolute value (0.8 radians by default), so a channel keyed still wobbles under it: the wobble of
    the easing the animator chose, not a turn the keys ask for. governed: governing's codes; key_values
    (K, C) the channels at the key frames."""
    turning = moving.copy()
    same = key_values[1:] == key_values[:-1]
    for c, code in enumerate(governed):
        if code is not None:
            turning[:, c] &= ~((code == ELASTIC) & same[:, c])
    return turning


def one_axis(turning, mode):
    """(K-1,) bool: the segment turns about one fixed axis, whatever its channels' timing: one Euler
    channel turns (or none: a hold, or easing that wobbles between equal keys), or an axis-angle's angle
    alone (turning (K-1, C) as turning_channels; mode the target's rotation mode)."""
    if mode == "QUATERNION":
        return np.zeros(len(turning), bool)
    if mode == "AXIS_ANGLE":
        return ~turning[:, 1:].any(axis=1)
    return turning.sum(axis=1) <= 1


def plan_segments(bits, reading, timing, about_one_axis):
    """From kind_bits and rotblend.read_playback: (resample kinds (K-1,) codes, keep (K-1,) bool:
    the original keys stay, use_arc (K-1,) bool: timed along the arc (arc_progress),
    timed_by_blender (K-1,) bool: a curve segment on Blender's timing (path_progress)).
    about_one_axis (K-1,): see one_axis; LINEAR there is already the constant-speed great arc, and is
    kept; other LINEAR segments become the arc they ask for."""
    tracked = reading["tracked"]  # elsewhere a turn no rotation vector holds: mixed, as Blender plays it
    on_arc = reading["on_arc"] & tracked
    still = (kind_is(bits, "constant") | kind_is(bits, "hold")) & tracked
    linear = kind_is(bits, "linear") & tracked
    # kept as Blender plays it: mixed kinds, untracked turns, and on Blender's timing what it already
    # plays about one axis (on the arc, or wobbling off it by an easing between equal keys: one_axis)
    mixed = ~still & ~linear & (kind_is(bits, "mixed") | ~tracked | ((on_arc | about_one_axis) & (timing == "keys")))
    codes = np.where(still, STILL, np.where(linear | mixed, LINE, CURVE)).astype(np.int32)
    keep = still | (linear & about_one_axis) | mixed
    use_arc = mixed & on_arc
    timed_by_blender = (codes == CURVE) & (timing == "keys")
    return codes, keep, use_arc, timed_by_blender


def sample_progress(frames, samples, segment_of, arc, timing, use_arc, timed_by_blender):
    """(S,) progress of each sample in its segment for rotblend.resample: NaN (the time fraction)
    except in segments timed along the arc or by Blender's timing."""
    out = np.full(len(samples), np.nan)
    inside = (segment_of >= 0) & (segment_of < len(frames) - 1)
    seg = np.where(inside, segment_of, 0)
    a = inside & use_arc[seg]
    c = inside & timed_by_blender[seg]
    out[a] = arc[a]
    out[c] = timing[c]
    return out


def segment_of(frames, t):
    """Index of the segment [frames[k], frames[k+1]) of each time; -1 before, K-1 at or after the last key."""
    return np.searchsorted(frames, t, side="right") - 1


KEY_GAP = 0.0125  # frames: Blender 4.0+ merges keys closer than 0.01 when an F-curve updates



class Mode(IntEnum):
    """How a segment is written (the plan's modes, blender/write.py writes them; per target an array
    of these codes: masks cost no Python step per segment): its old keys kept, one CONSTANT key, the
    samples held CONSTANT, the samples."""
    KEEP = 0
    STEP = 1
    STEPS = 2
    SAMPLES = 3


KEEP, STEP, STEPS, SAMPLES = Mode
REBAKED = (STEP, STEPS, SAMPLES)


def sampled_segments(key_frames, step):
    """(K-1,) bool: key segments of sampled motion, a step (or a frame) long or less: motion capture, an
    earlier bake. A bake with a tolerance fits their keys like samples, rather than keeping each."""
    return np.diff(key_frames) <= max(step, 1.0) + 1e-6


def with_keys(samples, frames):
    """The sample frames with every key frame inside their range added: keys stay keys. A sample
    nearer a key than KEY_GAP is left out, so that Blender never merges it into the key."""
    inside = frames[(frames >= samples[0] - 1e-9) & (frames <= samples[-1] + 1e-9)]
    if np.array_equal(samples, inside):  # every sample a key (keys on every frame): nothing to add
        return samples.copy()
    out = union(samples, inside)
    if not len(inside):
        return out
    i = np.clip(np.searchsorted(inside, out), 1, len(inside) - 1) if len(inside) > 1 else np.zeros(len(out), int)
    near = np.minimum(np.abs(out - inside[i]), np.abs(out - inside[np.maximum(i - 1, 0)])) < KEY_GAP
    return out[member(out, inside) | ~near]


def inside_every_segment(samples, frames, where):
    """The samples, and frames a third and two thirds into each segment `where` says that has fewer
    than two samples inside (keys on every frame): so that what Blender plays between those keys is
    read."""
    k = np.searchsorted(samples, frames)
    sparse = np.flatnonzero((np.diff(k) < 3) & where)  # the keys are samples: fewer than two between them
    h = frames[sparse + 1] - frames[sparse]
    third, two_thirds = frames[sparse] + h / 3, frames[sparse] + 2 * h / 3
    if len(sparse) == len(frames) - 1 and len(samples) == len(frames) and np.array_equal(samples, frames):
        path = np.empty(3 * len(frames) - 2)  # every sample a key, every segment read: they interleave
        path[0::3], path[1::3], path[2::3] = frames, third, two_thirds
        if (np.diff(path) > 0).all():  # (unless a segment is too short for its thirds to be frames of their own)
            return path
    return union(samples, third, two_thirds)


def near_keys(frames, timed, delta=1e-3):
    """Frames just before and just after each key of each timed segment (delta, or a tenth of a short
    segment), on both sides, whatever the segment on the other side: where Blender's speed at the key is
    read (rotblend.read_playback's key_speed; key_rate_warps)."""
    k = np.flatnonzero(timed)
    ends = union(k, k + 1)
    h = np.diff(frames)
    before, after = ends[ends > 0], ends[ends < len(frames) - 1]
    return union(frames[before] - np.minimum(delta, 0.1 * h[before - 1]),
                 frames[after] + np.minimum(delta, 0.1 * h[after]))


def key_rate_warps(frames, path, progress, timed, blender_speed, scheme_speed, cyclic=False):
    """Where to read Blender's timing so that the rebake passes each key at Blender's own angular
    speed: per `timed` segment, the end slopes (a, b) of a time warp w on [0, 1] (w(0) = 0, w(1) = 1,
    monotone), (K-1, 2), 1 where nothing changes.

    A timed segment k feeds the scheme's curve the fraction progress(t) of its way, and the rebake's
    speed at a key is the curve's mean speed along the segment (scheme_speed (K, 2): into, out of each
    key, per frame: rotblend.way_speeds) times the rate h_k * progress'(t). Reading Blender's progress
    at warped times t_k + h_k w(x) scales that rate by w' at the ends: so with w'(0) = Blender's speed /
    (scheme speed * rate) the rebake leaves key k at Blender's speed, and likewise arrives at key k+1.
    Where Blender comes back to a key from beyond it (an overshoot returning: progress past 1, falling
    to it), the rate is negative and the rebake comes back as fast: its size is what is scaled.
    blender_speed: Blender's speed at each key (K,), or into and out of it (K, 2), where its curve has
    a corner there (VECTOR or FREE handles): the rebake then keeps its direction through the key and
    takes each side's speed. The slopes stay within [0, 3], where a cubic warp is monotone (Fritsch and
    Carlson): timing never runs backwards; where they would go beyond, the speed at that key is
    Blender's only in part. Where the curve stands still (a hold's end) or Blender's timing (nearly)
    does at a key (its rate below 2% of the segment's mean), the slope stays 1."""
    K = len(frames)
    h = np.diff(frames)
    at = np.searchsorted(path, frames)
    still = 1e-3 * max(np.nanmax(scheme_speed, initial=0.0), 1e-12)
    target = np.array(blender_speed, dtype=float)
    target = np.stack([target, target], axis=1) if target.ndim == 1 else target.copy()
    if cyclic:  # the last key is the first again: one speed at the seam
        target[0, 1] = target[K - 1, 0] = 0.5 * (target[0, 1] + target[K - 1, 0])
    k = np.flatnonzero(timed)
    i, j = at[k] + 1, at[k + 1] - 1
    rate = np.stack([h[k] * progress[i] / (path[i] - frames[k]),  # the fraction fed to the curve, per frame
                     h[k] * (1.0 - progress[j]) / (frames[k + 1] - path[j])], axis=1)
    speed = np.stack([scheme_speed[k, 1], scheme_speed[k + 1, 0]], axis=1)  # out of key k, into key k+1
    want = np.stack([target[k, 1], target[k + 1, 0]], axis=1)
    # where Blender (nearly) stops at a key, its timing already eases into it: nothing to warp there
    ok = (speed > still) & (np.abs(rate) > 0.02)
    slopes = np.ones((K - 1, 2))
    with np.errstate(divide="ignore", invalid="ignore"):
        slopes[k] = np.where(ok, np.clip(want / (speed * np.abs(rate)), 0.0, 3.0), 1.0)
    return slopes


def warped_times(frames, samples, slopes, timed):
    """The samples' times, each timed segment's warped by its slopes (key_rate_warps); others as they are."""
    k = np.clip(segment_of(frames, samples), 0, len(frames) - 2)
    inside = (samples > frames[0]) & (samples < frames[-1]) & timed[k]
    h = np.diff(frames)[k]
    x = (samples - frames[k]) / h
    a, b = slopes[k, 0], slopes[k, 1]
    w = x * x * (3 - 2 * x) + a * x * (1 - x) ** 2 - b * x * x * (1 - x)
    return np.where(inside, frames[k] + h * w, samples)


def finer_frames(path, frames, coarse, factor=4):
    """The frames that read each coarse segment `factor` times as finely as the path does: evenly
    spaced from its key to the next (the keys among them), as np.linspace spaces them, all segments at
    once."""
    k = np.flatnonzero(coarse)
    if not len(k):
        return path[:0]
    start, stop = frames[k], frames[k + 1]
    num = factor * (np.searchsorted(path, stop, "right") - np.searchsorted(path, start) - 1) + 1
    seg = np.repeat(np.arange(len(k)), num)
    ends = np.cumsum(num)
    i = np.arange(ends[-1]) - (ends - num)[seg]
    extra = i * ((stop - start) / (num - 1))[seg] + start[seg]
    extra[ends - 1] = stop
    return extra


def bare_segments(frames, samples):
    """(K-1,) bool: segments with no sample strictly inside (keys a step apart or closer: motion capture,
    an earlier bake): a bake has nothing to write between their keys."""
    at = np.searchsorted(samples, frames)
    return np.diff(at) <= 1


SUBFRAMES = 16  # points per frame between samples where a bake writes: the played curve is checked there


def probe_frames(samples, frames, written, per_frame=SUBFRAMES):
    """The frames strictly between neighbouring samples inside each `written` segment ((K-1,) bool)
    where the played curve is read and checked: each interval cut into max(2, ceil(h * per_frame))
    equal parts, so that no two points are more than 1 / per_frame frame apart and every interval has
    its middle; and where a written segment meets one that is not, points 1 / per_frame and 2 / per_frame
    frame into that one, so that the corner at their key is measured alike on both sides. samples:
    sorted, every key frame among them."""
    if not written.any() or len(samples) < 2:
        return samples[:0]
    d = 1.0 / per_frame
    h = np.diff(frames)
    k = np.arange(1, len(frames) - 1)
    before = k[written[k] & ~written[k - 1] & (h[k - 1] > 3 * d)]  # into the segment before key k
    after = k[written[k - 1] & ~written[k] & (h[k] > 3 * d)]  # into the segment after it
    beside = union(frames[before] - d, frames[before] - 2 * d, frames[after] + d, frames[after] + 2 * d)
    beside = beside[~member(beside, samples)]
    return union(_between(samples, frames, written, per_frame), beside)


def _between(samples, frames, written, per_frame):
    """probe_frames' points between neighbouring samples of the written segments."""
    seg = np.clip(segment_of(frames, samples[:-1]), 0, len(frames) - 2)
    lo, hi = samples[:-1], samples[1:]
    use = written[seg] & (lo >= frames[0]) & (hi <= frames[-1])
    lo, hi = lo[use], hi[use]
    parts = np.maximum(2, np.ceil((hi - lo) * per_frame - 1e-9)).astype(int)
    inner = parts - 1
    which = np.repeat(np.arange(len(lo)), inner)
    j = np.arange(len(which)) - np.repeat(np.cumsum(inner) - inner, inner) + 1
    return lo[which] + (hi - lo)[which] * (j / parts[which])


def sign_flips(key_values):
    """(K-1,) bool: quaternion keys (K, 4) whose next key is stored with the other sign: Blender blends
    their components and turns the long way between them."""
    return np.einsum("ij,ij->i", key_values[:-1], key_values[1:]) < 0


def interleaved(fine, rows, fine_rows):
    """The rows of the samples (where fine is False, in order) and of the points between them (where it
    is True, in order) as one array, in the order of fine."""
    out = np.empty((len(fine),) + rows.shape[1:], dtype=np.result_type(rows, fine_rows))
    out[~fine], out[fine] = rows, fine_rows
    return out
