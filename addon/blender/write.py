"""Writing a rebaked channel into its F-curve in bulk (foreach_get/foreach_set): keys outside the
rebaked frames stay as they were, kept segments keep their keys and handles, and rebaked segments
get a key at each sample (a step gets one CONSTANT key), BEZIER with the rebake's own slopes (LINEAR
in LINEAR segments) and more between where Blender would stray from the rebake (rotblend.hermite_keys),
or, with a tolerance, the BEZIER keys the native fit chose (rotblend.fit_keys); a CONSTANT key holds
before each jump between Euler angle sets (with_holds)."""
from enum import IntEnum

import numpy as np

from ..core.frames import member, search
from ..core.segments import BEZIER, CONSTANT, KEEP, KEY_GAP, LINEAR, REBAKED, SAMPLES, STEP, STEPS, \
    sampled_segments, segment_of
from .read import BULK, ENUM, HANDLE_TYPES, KEY_PROPS, key_array

EASING = ("easing", "back", "amplitude", "period", "type")  # what only old keys need: new ones are LINEAR
HANDLE_NAMES = ("FREE", "ALIGNED", "VECTOR", "AUTO", "AUTO_CLAMPED")  # the handle types as codes (read.KEY_PROPS)
OLD_HANDLE = -1  # an old key's handle type, not read until write_keys keeps it
FREE = 0  # a handle Blender leaves where it is when it recomputes automatic handles
ALIGNED = 1  # the fit's smooth keys: Blender keeps the two handles on one line when they are edited
DEFAULT_HANDLE = 4  # AUTO_CLAMPED, what keyframe_points.add gives
BLENDER_HANDLE = np.array([0, 3, 2, 1, 4], np.int8)  # HANDLE_NAMES' values in Blender (HD_FREE, HD_ALIGN, ...)
FIT_HANDLES = ("left", "right", "left_x", "right_x")  # a fit's handle values and frames, per channel


class OldKeys:
    """An F-curve's keys before a rebake (None: a new curve, no keys), {property: (N, n) array} with
    "source": each key's index, each property read in bulk the first time it is asked for (a whole
    bake of keys on every frame keeps none of them, and needs their frames alone). The handle types
    are left None: write_keys reads those of the old keys it keeps, from the same F-curve, before it
    replaces them."""
    names = ("source",) + tuple(name for name, _, _ in KEY_PROPS)

    def __init__(self, fcurve):
        self.kps = fcurve.keyframe_points if fcurve is not None else ()
        self.arrays = {"source": np.arange(len(self.kps)).reshape(-1, 1)}

    def __getitem__(self, name):
        if name not in self.arrays:
            n, dtype = next((n, dtype) for p, n, dtype in KEY_PROPS if p == name)
            if name in HANDLE_TYPES:
                self.arrays[name] = np.full((len(self.kps), 1), OLD_HANDLE, dtype=ENUM)
            else:
                self.arrays[name] = key_array(self.kps, name, n, dtype)
        return self.arrays[name]

    def within(self, first, last):
        """Whether every key lies in [first, last]: of the sorted keys, the first and last alone read
        (unless their frames are already)."""
        if not len(self.kps):
            return True
        if "co" in self.arrays:
            return bool(first <= self.arrays["co"][0, 0] and self.arrays["co"][-1, 0] <= last)
        return bool(first <= self.kps[0].co[0] and self.kps[-1].co[0] <= last)

    def rows(self, name, index):
        """The property at these keys (indexes or a mask); nothing read where there are none."""
        index = np.flatnonzero(index) if np.asarray(index).dtype == bool else np.asarray(index, dtype=int)
        if len(index):
            return self[name][index]
        n, dtype = next(((n, dtype) for p, n, dtype in KEY_PROPS if p == name), (1, int))
        return np.empty((0, n), dtype=dtype)


def _new_keys(frames, values, interpolation, template):
    """Keys at (frames, values) with this interpolation (one, or one per key); other properties as the
    template's first key (OldKeys; None, or no keys: Blender's defaults)."""
    n = len(frames)
    co = np.stack([frames, values], axis=1)
    keys = {"co": co, "handle_left": co.copy(), "handle_right": co.copy(),
            "interpolation": np.broadcast_to(np.asarray(interpolation, ENUM), (n,)).reshape(n, 1).copy()}
    for name, m, dtype in BULK:  # the same row for every key: a read-only view of the template's, no copy
        if name not in keys:
            keys[name] = np.broadcast_to(template.rows(name, [0]).astype(dtype), (n, m)) \
                if template is not None and len(template.kps) else np.zeros((n, m), dtype)  # Blender's defaults
    for name in HANDLE_TYPES:
        keys[name] = np.full((n, 1), DEFAULT_HANDLE, dtype=ENUM)
    keys["source"] = np.full((n, 1), -1)
    return keys


def with_holds(samples, values, continued, key_frames, modes):
    """The samples with a hold before each jump of the channels inside a SAMPLES segment (where
    `continued`, from rotblend.to_channels, differs from `values`: the next sample is the same rotation
    on another branch, and Blender, interpolating each channel, would play neither between the two):
    a sample KEY_GAP before the jump, at the continued value, written as a CONSTANT key, so that Blender
    plays the path up to it and holds until the jump. Returns (samples, values, held: (S,) bool)."""
    jump = np.flatnonzero((continued[1:] != values[1:]).any(axis=1)) + 1
    if len(jump) and len(key_frames) > 1:
        seg = np.clip(segment_of(key_frames, samples[jump - 1]), 0, len(key_frames) - 2)
        jump = jump[(np.asarray(modes)[seg] == SAMPLES) & (samples[jump - 1] >= key_frames[0])
                    & (samples[jump] <= key_frames[-1])]
    else:
        jump = jump[:0]
    jump = jump[samples[jump] - samples[jump - 1] >= 2 * KEY_GAP]  # else Blender 4.0+ would merge the keys
    if not len(jump):
        return samples, values, np.zeros(len(samples), bool)
    samples = np.insert(samples, jump, samples[jump] - KEY_GAP)
    values = np.insert(values, jump, continued[jump], axis=0)
    held = np.zeros(len(samples), bool)
    held[jump + np.arange(len(jump))] = True
    return samples, values, held


def _among(modes, which):
    """(n,) bool: which of these segment modes (-1: no segment) are one of `which`."""
    return np.logical_or.reduce([modes == m for m in which])


class Layout:
    """What the rebuilt keys of a target's channels share (rebuilt_keys): per key frame its sample,
    the modes on either side and whether the fit left it out; the samples inside SAMPLES or STEPS
    segments that are keys, and which of them are CONSTANT. modes: (K-1,) KEEP, STEP, ...; samples hold
    every key frame; fit, held: see rebuilt_keys."""

    def __init__(self, key_frames, modes, samples, fit=None, held=None):
        K = len(key_frames)
        self.key_frames, self.samples = key_frames, samples
        self.before, self.after = np.concatenate([[-1], modes]), np.concatenate([modes, [-1]])
        self.at = np.searchsorted(samples, key_frames)
        self.next_to_kept = (self.before == KEEP) | (self.after == KEEP)
        self.changed = _among(self.before, REBAKED) | _among(self.after, REBAKED)
        self.dropped = ~fit["key"][self.at] if fit is not None else np.zeros(K, bool)  # keys of sampled motion
        self.held = held if held is not None else np.zeros(len(samples), bool)
        seg = np.clip(segment_of(key_frames, samples), 0, max(K - 2, 0))
        inner = np.ones(len(samples), bool)
        inner[self.at] = False
        inner &= (samples > key_frames[0]) & (samples < key_frames[-1])
        constant = np.zeros(len(samples), bool)
        if K > 1:
            inner &= _among(modes[seg], (SAMPLES, STEPS))
            if fit is not None:
                inner &= (modes[seg] == STEPS) | fit["key"]
            constant[inner] = (modes[seg[inner]] == STEPS) | self.held[inner]
        self.inner, self.constant = inner, constant


def rebuilt_keys(old, layout, key_signs, values, pin_ends=False, fit=None):
    """The channel's new keys: old keys outside [key_frames[0], key_frames[-1]] as they were; at each key
    frame its old key where a neighbouring segment is kept (its value and handles times key_signs), or
    where the curve beyond the rebaked frames still uses it (moved to the new value, handles with it),
    else a new one; inside each SAMPLES (STEPS) segment the samples, LINEAR (CONSTANT). pin_ends: the
    end keys keep their old values (a frame range's: the rebake meets Blender there, and the curve
    beyond must not move by a rounding). layout: a Layout of the target's key frames, segment modes
    (KEEP, STEP, STEPS or SAMPLES) and samples; values: the channel at the samples. An old key next to
    a changed segment gets FREE handles, so that Blender, recomputing automatic handles from its new
    neighbours, does not move them. fit (see fitted_keys, one channel's: channel_fit), as the
    layout's: inside SAMPLES segments only the fit's keys, BEZIER, with its handles, and key frames it
    left out are no keys. The layout's held (see with_holds): samples that are CONSTANT keys, fit or
    no fit. All in arrays: no Python step per key."""
    eps = 1e-6
    key_frames, samples, at = layout.key_frames, layout.samples, layout.at
    K = len(key_frames)
    if layout.next_to_kept.any() or not old.within(key_frames[0] - eps, key_frames[-1] + eps):
        f_old = old["co"][:, 0]
        j = np.clip(search(f_old, key_frames, -eps), 0, max(len(f_old) - 1, 0))  # the old key at each key frame
        match = (np.abs(f_old[j] - key_frames) < eps) if len(f_old) else np.zeros(K, bool)
        ahead, behind = f_old < key_frames[0] - eps, f_old > key_frames[-1] + eps
        beyond = np.zeros(K, bool)  # the curve outside the rebaked frames still uses the end keys
        beyond[0] = ahead.any()
        beyond[-1] |= behind.any()
        reuse = match & (layout.next_to_kept | beyond) & ~layout.dropped
    else:  # no segment kept and no old key beyond the rebaked frames: none stays, nor are their frames read
        j, reuse = None, np.zeros(K, bool)
        ahead = behind = np.zeros(len(old.kps), bool)
    # where no old key stays, new keys need no template: their easing is not written (write_keys)
    template = old if (reuse.any() or ahead.any() or behind.any()) else None

    kept = _kept_keys(old, layout, j, reuse, key_signs, values, pin_ends) if reuse.any() else None
    after = layout.after
    fresh = ~reuse & ~layout.dropped
    # the new keys, all at samples (which hold every key frame), in their order: at the key frames
    # where no old key stays, and at the samples strictly inside each SAMPLES or STEPS segment
    constant = layout.constant.copy()
    constant[at[fresh]] = _among(after[fresh], (STEP, STEPS))
    new = layout.inner.copy()
    new[at[fresh]] = True
    made = _new_keys(samples[new], values[new], np.where(constant[new], CONSTANT, LINEAR), template)

    middle = {n: np.concatenate([kept[n], made[n]]) for n in old.names} if kept is not None else made
    if fit is not None:
        _fitted_handles(middle, samples, fit)
        middle["interpolation"][np.concatenate([np.zeros(len(middle["co"]) - len(made["co"]), bool),
                                                layout.held[new]]), 0] = CONSTANT
    if middle is made and not ahead.any() and not behind.any():
        return made  # nothing old stays (a whole bake of keys on every frame): already in order
    order = np.argsort(middle["co"][:, 0], kind="stable")
    parts = [{n: old.rows(n, ahead) for n in old.names}, {n: v[order] for n, v in middle.items()},
             {n: old.rows(n, behind) for n in old.names}]
    return {n: np.concatenate([p[n] for p in parts]) for n in old.names}


def _kept_keys(old, layout, j, reuse, key_signs, values, pin_ends):
    """The old keys j[reuse] that stay at their key frames (rebuilt_keys): value and handles times
    the key's sign, moved to the new value where no kept segment holds them, FREE handles next to a
    changed segment, and the interpolation of the segment after them where that is rebaked."""
    kept = {n: old.rows(n, j[reuse]).copy() for n in old.names}
    pinned = np.zeros(len(reuse), bool)
    pinned[[0, -1]] = pin_ends
    shift = np.where((layout.next_to_kept | pinned)[reuse], 0.0, values[layout.at[reuse]] - kept["co"][:, 1])
    for n in ("co", "handle_left", "handle_right"):
        kept[n][:, 1] = kept[n][:, 1] * key_signs[reuse] + shift
    for n in HANDLE_TYPES:
        kept[n][layout.changed[reuse]] = FREE
    after = layout.after[reuse]
    rebaked_after = _among(after, REBAKED)
    kept["interpolation"][rebaked_after, 0] = np.where(_among(after[rebaked_after], (STEP, STEPS)), CONSTANT, LINEAR)
    return kept


def _fitted_handles(keys, samples, fit):
    """Gives the keys at the fit's key frames the fit's handles: BEZIER where a fitted segment starts,
    ALIGNED handles at its smooth keys, FREE at the others."""
    i = np.clip(np.searchsorted(samples, keys["co"][:, 0]), 0, len(samples) - 1)
    at = (np.abs(samples[i] - keys["co"][:, 0]) < 1e-6) & fit["key"][i]
    for side in ("left", "right"):
        x = fit[side + "_x"][i]
        has = at & np.isfinite(x)
        keys["handle_" + side][has] = np.stack([x[has], fit[side][i][has]], axis=1)
        keys[f"handle_{side}_type"][at, 0] = np.where(fit["aligned"][i][at], ALIGNED, FREE)
        if side == "right":
            keys["interpolation"][has, 0] = BEZIER


def _no_keys(S, C):
    """fitted_keys' form for S samples of C channels, with no key yet."""
    return {"key": np.zeros(S, bool), "aligned": np.zeros(S, bool),
            **{name: np.full((S, C), np.nan) for name in FIT_HANDLES}}


def _take(fit, at, keys):
    """Puts the native keys (rotblend.fit_keys, hermite_keys: their handles) at the samples `at`."""
    fit["key"][at] = True
    for name in ("aligned", *FIT_HANDLES):
        fit[name][at] = keys[name]


class Piece(IntEnum):
    """How the played curve between two neighbouring points is written (rotblend.hermite_keys'
    pieces): BEZIER keys, LINEAR keys, or not written (no key added there)."""
    CUBIC = 0
    LINEAR = 1
    NONE = 2


SUBFRAME_BOUND = 0.01  # degrees: how far a bake with a key every step plays from the rebake at any instant


def pieces_of(samples, key_frames, modes, linear, held):
    """(S-1,) how each piece between neighbouring samples is played (rotblend.hermite_keys): cubic in
    SAMPLES segments, linear where the segment is a great arc (`linear` (K-1,): LINEAR keys stay
    LINEAR), none elsewhere and from a hold to its jump (with_holds: a CONSTANT key)."""
    seg = np.clip(segment_of(key_frames, samples[:-1]), 0, max(len(key_frames) - 2, 0))
    written = (np.asarray(modes)[seg] == SAMPLES) & ~held[:-1]
    piece = np.where(np.asarray(linear)[seg], Piece.LINEAR, Piece.CUBIC)
    return np.where(written, piece, Piece.NONE).astype(np.uint8)


def hermite_keys(native, samples, values, modes, linear, key_frames, mode, fine, held, tolerance):
    """The keys of a bake with a key every step, in fitted_keys' form: every sample (not the points
    between, `fine`) a key, BEZIER with the rebake's own slopes in its curve segments, LINEAR in its
    great arcs; and keys added between where Blender's playback of them strays more than `tolerance`
    (radians) from the rebake at any point (rotblend.hermite_keys). Returns (fit, the largest angle, the
    frame where it is)."""
    S, C = values.shape
    corners = member(samples, key_frames) | held
    corners[1:] |= held[:-1]  # the jump after a hold
    r = native.hermite_keys(samples, values, mode, ~fine | held | corners, corners,
                            pieces_of(samples, key_frames, modes, linear, held), tolerance, min_gap=KEY_GAP)
    fit = _no_keys(S, C)
    _take(fit, r["at"], r)
    return fit, r["max_angle"], float(samples[r["worst"]])


def fit_curves(samples, values, modes, key_frames, mode, tolerance, step, held=None, fine=None):
    """What to fit for the fewest BEZIER keys with which Blender plays `values` (S, channels) at
    `samples` within `tolerance` (radians) in each run of SAMPLES segments: (fitted_keys' form with the
    keys kept, and [(first sample, rotblend.fit_keys' arguments)]; one fit for all channels of a
    target, so they share their key frames; fitted_keys puts the fits in). Key frames are kept as
    keys, except where the keys are themselves samples of motion: a key at most a step (or a frame)
    from its neighbours on both sides, as motion capture and earlier bakes have, is fitted within the
    tolerance like any sample. held (see with_holds): samples that end a fit, CONSTANT up to the jump
    after them, where the next fit starts. fine: points between the samples, checked like them but
    never keys."""
    S, C = values.shape
    fit = _no_keys(S, C)
    modes = np.asarray(modes)
    at = np.searchsorted(samples, key_frames)
    fit["key"][at] = True  # every key frame, unless a fit leaves it out
    sampled = sampled_segments(key_frames, step)
    # a sampled hold needs only its first key: each key frame between two STEP segments of sampled
    # motion that holds the value before it is left out (exact: a CONSTANT key holds until the next)
    inner = np.arange(1, len(key_frames) - 1)
    same = np.all(values[at[inner]] == values[at[inner - 1]], axis=1)
    fit["key"][at[inner]] &= ~((modes[inner - 1] == STEP) & (modes[inner] == STEP) & sampled[inner - 1] &
                               sampled[inner] & same)
    curves = []
    k = 0
    modes = modes.tolist()  # stepped through one by one: Python's ints
    while k < len(modes):
        if modes[k] != SAMPLES:
            k += 1
            continue
        end = k
        while end < len(modes) and modes[end] == SAMPLES:
            end += 1  # the run is segments k .. end-1, keys k .. end
        a, b = at[k], at[end]
        fixed = np.zeros(b - a + 1, bool)
        keys = np.arange(k, end + 1)
        inner = keys[1:-1]
        fixed[at[inner] - a] = ~(sampled[inner - 1] & sampled[inner])
        fit["key"][a + 1:b] = False
        hold = np.flatnonzero(held[a + 1:b]) + a + 1 if held is not None else []
        for p, q in zip([a, *(h + 1 for h in hold)], [*hold, b]):  # one fit up to each hold, one from the jump on
            if q == p:
                continue  # a jump onto the run's last key: nothing between them to fit
            checks = None
            if fine is not None:  # the ends of a fit are keys, even where a jump falls between samples
                checks = fine[p:q + 1].copy()
                checks[[0, -1]] = False
            curves.append((p, {"times": samples[p:q + 1], "values": values[p:q + 1], "mode": mode,
                               "fixed": fixed[p - a:q - a + 1], "tolerance": tolerance, "checks": checks}))
        k = end
    return fit, curves


def fitted_keys(fit, curves, results):
    """fit_curves' keys with its curves' fits (rotblend.fit_keys' dicts, in their order) put in:
    ({"key", "aligned"}: (S,) arrays, "left", "right" (handle values) and "left_x", "right_x" (their
    frames, each channel's own): (S, channels); the largest angle the fits measured), for rebuilt_keys,
    one channel's column each."""
    worst = 0.0
    for (p, _), r in zip(curves, results):
        _take(fit, p + r["at"], r)
        worst = max(worst, r["max_angle"])
    return fit, worst


def channel_fit(fit, c):
    """The fit of one channel, for rebuilt_keys."""
    if fit is None:
        return None
    return {**fit, **{name: fit[name][:, c] for name in FIT_HANDLES}}


def _buffer(a):
    """A key property for foreach_set in the type Blender stores (float32 for floats: copied directly,
    rounded as Blender would round a float64)."""
    return np.ascontiguousarray(a, dtype=np.float32 if a.dtype == np.float64 else a.dtype).ravel()


def add_keys(kps, n):
    """Adds n keys with Blender's defaults to keyframe_points, as kps.add(n) does, without faulting in
    fresh memory: into an empty curve Blender allocates zeroed memory, and its allocator (jemalloc)
    zeroes a reused block by handing its pages back to the system, so that every page of the new keys
    faults in again, which a rig of millions of keys feels. One key first, then the
    rest: growing a curve reallocates without zeroing, and reuses the blocks of keys just cleared."""
    if n:
        kps.add(1)
    if n > 1:
        kps.add(n - 1)


def _set_handle_types(kps, name, codes):
    """Sets each key's handle type `name` to HANDLE_NAMES[code]: in bulk, checked on a key that is not
    the default (Blender 3.4's foreach_set writes nothing there), else key by key where not the default."""
    other = np.flatnonzero(codes != DEFAULT_HANDLE)
    if not len(other):
        return
    kps.foreach_set(name, BLENDER_HANDLE[codes])
    if getattr(kps[int(other[0])], name) == HANDLE_NAMES[codes[other[0]]]:
        return
    for i in other:
        setattr(kps[int(i)], name, HANDLE_NAMES[codes[i]])


def write_keys(fcurve, keys):
    """Replaces every key of fcurve by keys ({property: (N, n) array}, with "source": the index of the
    old key each one keeps, -1 for a new one)."""
    kps = fcurve.keyframe_points
    source = keys["source"][:, 0]
    kept = (source >= 0).any()
    for name in HANDLE_TYPES if kept else ():  # the kept old keys' handle types, read before they are replaced
        col = keys[name][:, 0]
        for i in np.flatnonzero(col == OLD_HANDLE):
            col[i] = HANDLE_NAMES.index(getattr(kps[int(source[i])], name))
    # every handle automatic (new keys, or old ones that were): fcurve.update() places them all
    automatic = all((keys[name][:, 0] == DEFAULT_HANDLE).all() for name in HANDLE_TYPES)
    kps.clear()
    add_keys(kps, len(keys["co"]))
    for name, _, _ in BULK:
        if name in EASING and not kept:
            continue  # all new LINEAR keys: Blender's defaults serve
        if name in ("handle_left", "handle_right") and automatic:
            continue
        kps.foreach_set(name, _buffer(keys[name]))
    if not automatic:
        for name in HANDLE_TYPES:
            _set_handle_types(kps, name, keys[name][:, 0])
        for name in ("handle_left", "handle_right"):  # again: setting a handle type may have moved them
            kps.foreach_set(name, _buffer(keys[name]))
    fcurve.update()
    return len(keys["co"])
