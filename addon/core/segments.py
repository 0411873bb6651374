"""What each key segment of a target is, from its F-curves and from the native reading of Blender's
own playback, and so how the bake treats it. bpy-free: arrays in, arrays out.

The rule: the path between keys is rotblend's; the timing, the turns and the kind of each segment are
the F-curves'. A segment is
- kept (its original keys and handles stay, so it plays exactly as before) where it is a step
  (CONSTANT), a hold (no channel moves), a segment Blender already plays on the great arc of its turn
  (one axis, any easing or handles), one whose channels disagree about its kind (`mixed`: rotblend
  cannot tell what was meant, so it changes nothing there), or one that turns a full turn or more
  while its axis drifts (no single turn vector holds it: see rotblend.read_playback);
- rebaked as a great arc at constant speed where its moving channels are LINEAR;
- rebaked on the scheme's curve where they are BEZIER or an easing mode, travelled with Blender's own
  timing for the segment (timing 'keys') or the scheme's (timing 'scheme').
"""
import numpy as np

# Blender's keyframe interpolation, as foreach_get reads it
CONSTANT, LINEAR = 0, 1
# rotblend.resample's segment kinds
CURVE, LINE, STILL = 0, 1, 2


def channel_kinds(frames, channels, moving):
    """Per segment of `frames` (K,), what its moving channels say: 'hold' (none moves), 'constant',
    'linear', 'curve' (BEZIER or easing), or 'mixed' where they disagree.
    channels: per channel (key_frames, interpolation codes) or None (no F-curve: it never moves);
    moving: (K-1, channels) bool."""
    kinds = []
    governing = []
    for ch in channels:
        if ch is None:
            governing.append(None)
            continue
        kf, codes = ch
        # the key that governs each segment: the channel's last key at or before its start
        i = np.clip(np.searchsorted(kf, frames[:-1] + 1e-9, side="right") - 1, 0, len(kf) - 1)
        governing.append(np.asarray(codes)[i])
    for k in range(len(frames) - 1):
        seen = set()
        for c, g in enumerate(governing):
            if g is None or not moving[k, c]:
                continue
            code = int(g[k])
            seen.add("constant" if code == CONSTANT else "linear" if code == LINEAR else "curve")
        kinds.append("hold" if not seen else seen.pop() if len(seen) == 1 else "mixed")
    return kinds


def moving_channels(frames, path, values):
    """(K-1, C) bool: whether each channel changes anywhere in each segment [frames[k], frames[k+1]]
    (path (P,) frames holding every key frame, values (P, C) there)."""
    at = np.searchsorted(path, frames)
    out = np.zeros((len(frames) - 1, values.shape[1]), bool)
    for k in range(len(frames) - 1):
        seg = values[at[k]:at[k + 1] + 1]
        out[k] = (seg != seg[0]).any(axis=0)
    return out


def plan_segments(kinds, reading, frames, path, timing):
    """From channel_kinds and rotblend.read_playback (read along `path`): (resample kinds (K-1,)
    codes, keep (K-1,) bool: the original keys stay, use_arc (K-1,) bool: timed along the arc
    (arc_progress), use_chord (K-1,) bool: timed by the channels (chord_progress)).
    A LINEAR segment is kept only where Blender already plays it at constant speed on the arc (one
    Euler channel); elsewhere it becomes the constant-speed great arc it asks for."""
    n = len(kinds)
    codes = np.full(n, CURVE, np.int32)
    keep = np.zeros(n, bool)
    use_arc = np.zeros(n, bool)
    use_chord = np.zeros(n, bool)
    at = np.searchsorted(path, frames)
    for k, kind in enumerate(kinds):
        on_arc = bool(reading["on_arc"][k])
        if not reading["tracked"][k]:  # a turn no rotation vector holds: as Blender plays it
            kind = "mixed"
        if kind in ("constant", "hold"):
            codes[k], keep[k] = STILL, True
        elif kind == "linear":
            seg = slice(at[k], at[k + 1])
            fraction = (path[seg] - frames[k]) / (frames[k + 1] - frames[k])
            codes[k] = LINE
            # within what float32 curves can say: a millionth of the segment
            keep[k] = on_arc and np.allclose(reading["arc_progress"][seg], fraction, rtol=0, atol=1e-6)
        elif kind == "mixed" or (on_arc and timing == "keys"):
            codes[k], keep[k], use_arc[k] = LINE, True, on_arc
        else:
            use_chord[k] = timing == "keys"
    return codes, keep, use_arc, use_chord


def sample_progress(frames, samples, segment_of, arc, chord, use_arc, use_chord):
    """(S,) progress of each sample in its segment for rotblend.resample: NaN (the time fraction)
    except in segments timed along the arc or by the channels."""
    out = np.full(len(samples), np.nan)
    inside = (segment_of >= 0) & (segment_of < len(frames) - 1)
    seg = np.where(inside, segment_of, 0)
    a = inside & use_arc[seg]
    c = inside & use_chord[seg]
    out[a] = arc[a]
    out[c] = chord[c]
    return out


def segment_of(frames, t):
    """Index of the segment [frames[k], frames[k+1]) of each time; -1 before, K-1 at or after the last key."""
    return np.searchsorted(frames, t, side="right") - 1


def with_keys(samples, frames):
    """The sample frames with every key frame inside their range added: keys stay keys."""
    inside = frames[(frames >= samples[0] - 1e-9) & (frames <= samples[-1] + 1e-9)]
    out = np.union1d(samples, inside)
    # a sample within 1e-6 of a key is that key (no two keys on one frame)
    near = np.abs(out[:, None] - inside[None, :]).min(axis=1, initial=np.inf) < 1e-6 if len(inside) else np.zeros(len(out), bool)
    is_key = np.isin(out, inside)
    return out[is_key | ~near]


def refine(path, frames, coarse, factor=4):
    """The path with `factor` times as many frames in each coarse segment."""
    extra = [np.linspace(frames[k], frames[k + 1], factor * (np.count_nonzero(
        (path >= frames[k]) & (path <= frames[k + 1])) - 1) + 1) for k in np.flatnonzero(coarse)]
    return np.union1d(path, np.concatenate(extra)) if extra else path
