"""Blender's own playback of a target's rotation channels, read along a path of frames: what each
key segment turns (read_path), Blender's timing of it (blender_timing), and its motion where a kept
segment meets a rebaked one (junction_velocities). plan.plan_target reads with these."""
import numpy as np

from ..core import frames as frames_mod
from ..core import segments
from .read import channel_quats


def short_turns(target, options):
    """Whether the target's turns are the short way between its keys (quaternion targets, unless asked
    for the turns Blender plays) rather than those of Blender's path."""
    return target.rotation_mode == "QUATERNION" and options.quaternion_turns == "short"


def read_path(native, target, channel_values, frames, path, values, smooth, short):
    """Blender's playback (read.ChannelValues) along the path (its raw channel values there given),
    finer where it turns more than 45 degrees between two path frames (so that no turn is missed;
    only in `smooth` segments: a step's jump stays a jump however finely it is read): (path, raw
    channel values there, the same as quaternions, rotblend.read_playback)."""
    mode = target.rotation_mode
    for refined in range(8):
        quats = channel_quats(native, mode, values)
        coarse = native.coarse_segments(frames, path, quats) & smooth
        # still coarse 4^7 times finer: a jump (channels through zero), read as it is
        if not coarse.any() or refined == 7:
            break
        path, values = channel_values.also(path, values, segments.finer_frames(path, frames, coarse))
    return path, values, quats, native.read_playback(frames, path, quats, values, short_turns=short)


def blender_timing(native, target, channel_values, frames, samples, path, values, timed, way_speeds, cyclic,
                   short, key_speeds=None, long_way=None):
    """Blender's progress through each timed segment at the samples (the fraction of its path's way
    done, which the rebake's curve travels by its own way: rotblend.resample), read at warped times so
    that the rebake passes each key at Blender's own angular speed, into and out of it
    (core.segments.key_rate_warps, over the curve's way_speeds): at a key
    where a kept segment meets it, the speed Blender plays there (`key_speeds`, junction_velocities;
    NaN elsewhere). A segment Blender plays the long way (`long_way` (K-1,): quaternion keys of the
    other sign, which the rebake mends) is timed by the scheme, not by the spin Blender plays (nor by
    its channels' easing, which that spin shapes too), warped so that it meets the segments on either
    side at their speeds. path, values: Blender's playback read so far (every key frame among them,
    and every sample but the points between them); its rate at the keys is read just next to them."""
    mode = target.rotation_mode

    def read_also(have, have_values, wanted):
        """(frames, rotblend.read_playback) along have and wanted, Blender read at the new ones."""
        at, v = channel_values.also(have, have_values, wanted)
        return at, native.read_playback(frames, at, channel_quats(native, mode, v), v, short_turns=short)

    def progress(at, reading):  # Blender's, but the scheme's own along a long way: the time
        if long_way is None or not long_way.any():
            return reading["path_progress"]
        seg = np.clip(segments.segment_of(frames, at), 0, len(frames) - 2)
        time = (at - frames[seg]) / np.diff(frames)[seg]
        return np.where(long_way[seg] & (at < frames[-1]), time, reading["path_progress"])

    at, reading = read_also(path, values, segments.near_keys(frames, timed))
    into, out = (np.linalg.norm(reading[f"velocity_{n}"], axis=1) for n in ("into", "out"))
    # Blender's speed into and out of each key: one where its curve is C1 there, two at a corner
    speed = np.stack([np.where(np.isfinite(into), into, reading["key_speed"]),
                      np.where(np.isfinite(out), out, reading["key_speed"])], axis=1)
    if long_way is not None and long_way.any():  # the other side's speed, where one side spins the long way
        before, after = np.r_[False, long_way], np.r_[long_way, False]
        other = np.where(before & ~after, out, np.where(after & ~before, into, np.nan))
        # (at the track's ends there is no other side)
        speed = np.where(np.isfinite(other)[:, None], other[:, None], speed)
    if key_speeds is not None:
        speed = np.where(np.isfinite(key_speeds)[:, None], key_speeds[:, None], speed)
    slopes = segments.key_rate_warps(frames, at, progress(at, reading), timed, speed, way_speeds, cyclic)
    if (slopes == 1).all() and frames_mod.member(samples, at).all():
        return progress(at, reading)[np.searchsorted(at, samples)]
    warped = segments.warped_times(frames, samples, slopes, timed)
    keys = np.searchsorted(path, frames)
    at, reading = read_also(frames, values[keys], warped)
    return progress(at, reading)[np.searchsorted(at, warped)]


def junction_velocities(native, target, channel_values, frames, codes, as_blender, short, key_quats, speeds):
    """Where a segment Blender plays on meets a rebaked curve, at their key: (K, 3) the velocity the
    rebake takes there (rotblend.resample's velocities): the direction Blender's motion has on the side
    it plays, at the scheme's own speed there (scheme_speeds of the key rotations with the scheme's
    `speeds` options, without velocities: a cubic's tangent shapes its path, Blender's eased speed would
    bend it); and (K,) Blender's speed there, which the timing then meets (blender_timing): C1 across
    the key. NaN elsewhere, and where Blender stands still there (no direction to take; the timing meets
    it at rest). (None, None) where there is no such key. Read from Blender's playback 1/64 and 1/32
    frame from the key (second order)."""
    kept = as_blender & (codes != segments.STILL)
    curve = ~as_blender & (codes == segments.CURVE)
    into, out = np.zeros(len(frames), bool), np.zeros(len(frames), bool)
    into[1:-1], out[1:-1] = kept[:-1] & curve[1:], curve[:-1] & kept[1:]
    if not (into.any() or out.any()):
        return None, None
    h = np.diff(frames)
    d_in, d_out = np.minimum(1 / 64, h[:-1] / 4)[into[1:-1]], np.minimum(1 / 64, h[1:] / 4)[out[1:-1]]
    near = frames_mod.union(frames, frames[into] - d_in, frames[into] - 2 * d_in, frames[out] + d_out,
                            frames[out] + 2 * d_out)
    values = channel_values.at(near)
    r = native.read_playback(frames, near, channel_quats(native, target.rotation_mode, values), values,
                             short_turns=short)
    v = np.full((len(frames), 3), np.nan)
    v[into], v[out] = r["velocity_into"][into], r["velocity_out"][out]
    speed = np.linalg.norm(v, axis=1)
    natural = native.scheme_speeds(frames, key_quats, **speeds)
    own = np.where(into, natural[:, 1], natural[:, 0])  # the run's own speed out of, into the key
    moving = (into | out) & (speed > 1e-9) & np.isfinite(own)
    v[~moving] = np.nan
    v[moving] *= (own[moving] / speed[moving])[:, None]
    return v, np.where(into | out, speed, np.nan)
