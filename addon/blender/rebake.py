"""The rebake: every plan's rotations at its samples in one native call (rotblend.resample_many over
all targets end to end), with Blender's own playback where it already plays a segment right; and,
in a smoothing bake, those rotations smoothed (rotblend.smooth)."""
import numpy as np

from ..core import segments, smoothing


def _offsets(arrays):
    return np.cumsum([0] + [len(a) for a in arrays])


def resample(native, plans, options):
    """One native call for all plans: the rebaked rotations at each plan's samples, a list of (S, 4)
    arrays. Where Blender already plays a segment right, what it holds is Blender's own playback."""
    offsets = _offsets([p.samples for p in plans])
    q = native.resample_many(
        _offsets([p.key_frames for p in plans]), np.concatenate([p.key_frames for p in plans]),
        np.vstack([p.key_quats for p in plans]), offsets, np.concatenate([p.samples for p in plans]),
        method=options.method, scheme=options.scheme, knots=options.knots, tangents=options.tangents,
        order=[p.order for p in plans],
        turns=np.vstack([p.turns for p in plans]), kinds=np.concatenate([p.kinds for p in plans]),
        progress=np.concatenate([p.progress for p in plans]), cyclic=[p.cyclic for p in plans],
        velocities=None if all(p.velocities is None for p in plans) else np.vstack(
            [p.velocities if p.velocities is not None else np.full((len(p.key_frames), 3), np.nan) for p in plans]))
    out = []
    for n, p in enumerate(plans):
        r = q[offsets[n]: offsets[n + 1]]
        seg = segments.segment_of(p.key_frames, p.samples)
        blender = (seg >= 0) & (seg < len(p.key_frames) - 1)
        blender[blender] = p.as_blender[seg[blender]]
        r[blender] = p.blender_quats[blender] / np.linalg.norm(p.blender_quats[blender], axis=1, keepdims=True)
        out.append(smoothed(native, p, r, options) if options.smoothing else r)
    return out


def smoothed(native, plan, rotations, options):
    """The plan's rotations smoothed over its steps, the points between them following, what the
    animator set kept (core.smoothing)."""
    between, kept = smoothing_points(plan, options)
    if (~between & ~kept).sum() < 2:
        return rotations
    filter_ = dict(options.smoothing, fps=plan.fps) if "cutoff_hz" in options.smoothing else options.smoothing
    return native.smooth(plan.samples, rotations, keep=kept, between=between, **filter_)


STILL = 1e-6  # radians: a segment turning less holds still (quaternion keys of one rotation, of either sign)


def smoothing_points(plan, options):
    """(between, kept) of the plan's points for rotblend.smooth (core.smoothing.points): what the plan
    keeps stays, and so does a segment that turns through nothing (a hold keyed with quaternions of
    either sign, which the rebake plays still)."""
    still = np.linalg.norm(plan.turns, axis=1) < STILL
    return smoothing.points(plan.samples, plan.fine, plan.origin, options.step, plan.key_frames, plan.keep | still,
                            segments.kind_is(plan.kind_bits, "constant"), plan.span)
