"""The bake: read every target, check everything, resample all targets in one native call, write.
Nothing is changed until every target has passed its checks."""
import time
from dataclasses import dataclass

import numpy as np

from ..core import frames as frames_mod
from ..core import report as report_mod
from ..core import segments
from ..core.checks import Refusal, check_key_values
from . import fcurves, read, write
from .targets import CHANNELS, EULER_MODES


@dataclass
class Plan:
    target: object
    anim_data: object
    action: object
    prop: str
    curves: list
    key_frames: np.ndarray  # (K,) every frame any rotation channel is keyed at, in the range
    key_values: np.ndarray  # (K, channels) Blender's raw channel values there
    key_quats: np.ndarray  # (K, 4) the same as quaternions (quaternion mode: raw; the module normalizes)
    samples: np.ndarray  # (S,) the baked frames: every step, and every key frame
    sample_values: np.ndarray  # (S, channels) Blender's raw channel values there
    blender_quats: np.ndarray  # (S, 4) the same as quaternions: what Blender plays
    order: str
    channel_kinds: list  # (K-1) per segment: hold, constant, linear, curve or mixed (core.segments)
    kinds: np.ndarray  # (K-1,) rotblend.resample's kind codes
    turns: np.ndarray  # (K-1, 3) each segment's turn, from Blender's own path
    progress: np.ndarray  # (S,) Blender's timing where it is kept, else NaN
    keep: np.ndarray  # (K-1,) the segment keeps its original keys: Blender already plays it right
    as_blender: np.ndarray  # (K-1,) the rebake there is Blender's own playback (kept, or baked through)
    tracked: np.ndarray  # (K-1,) its turn is one rotation vector (rotblend.read_playback)
    cyclic: bool  # the keys loop (a Cycles modifier on every rotation channel): the bake loops seamlessly


def channel_quats(native, mode, values):
    """Blender's rotation channel values (N, channels) in rotation mode `mode` as (N, 4) quaternions."""
    if mode == "QUATERNION":
        return values
    if mode == "AXIS_ANGLE":
        return native.axis_angles_to_quats(values)
    return native.eulers_to_quats(values, mode)


def short_turns(target, options):
    """Whether the target's turns are the short way between its keys (quaternion targets, unless asked
    for the turns Blender plays) rather than those of Blender's path."""
    return target.rotation_mode == "QUATERNION" and options.quaternion_turns == "short"


def read_path(native, target, prop, curves, frames, path, values, smooth, short):
    """Blender's playback along the path (its raw channel values there given), finer where it turns
    more than 45 degrees between two path frames (so that no turn is missed; only in `smooth`
    segments: a step's jump stays a jump however finely it is read): (path, raw channel values there,
    the same as quaternions, rotblend.read_playback)."""
    mode = target.rotation_mode
    for _ in range(8):
        quats = channel_quats(native, mode, values)
        reading = native.read_playback(frames, path, quats, values, short_turns=short)
        coarse = reading["coarse"] & smooth
        if not coarse.any():
            break
        path = segments.refine(path, frames, coarse)
        values = read.values_at(target, prop, curves, path)
    return path, values, quats, reading


def blender_timing(native, target, prop, curves, frames, samples, path, values, timed, scheme_speeds, cyclic,
                   short):
    """Blender's progress through each timed segment at the samples, read at warped times so that the
    rebake passes each key at Blender's own angular speed (core.segments.key_rate_warps). path,
    values: Blender's playback read so far (every key frame among them); its rate at the keys is read
    just next to them."""
    mode = target.rotation_mode

    def read_also(have, have_values, wanted):
        """(frames, raw values, rotblend.read_playback) along have and wanted, Blender read at the new ones."""
        new = np.setdiff1d(wanted, have)
        at = np.union1d(have, new)
        v = np.empty((len(at), have_values.shape[1]))
        v[np.searchsorted(at, have)] = have_values
        v[np.searchsorted(at, new)] = read.values_at(target, prop, curves, new)
        return at, native.read_playback(frames, at, channel_quats(native, mode, v), v, short_turns=short)

    at, reading = read_also(path, values, segments.near_keys(frames, timed))
    slopes = segments.key_rate_warps(frames, at, reading["path_progress"], timed, reading["key_speed"],
                                     scheme_speeds, cyclic)
    if (slopes == 1).all():
        return reading["path_progress"][np.searchsorted(at, samples)]
    warped = segments.warped_times(frames, samples, slopes, timed)
    keys = np.searchsorted(path, frames)
    at, reading = read_also(frames, values[keys], warped)
    return reading["path_progress"][np.searchsorted(at, warped)]


def cycles(target, prop, curves):
    """Whether the target's rotation loops: every keyed rotation channel has a Cycles modifier that
    repeats (with or without offset). Raises Refusal where only some do, or where one mirrors."""
    keyed = [fc for fc in curves if fc is not None and len(fc.keyframe_points)]
    with_cycles = [fc for fc in keyed if any(m.type == "CYCLES" for m in fc.modifiers)]
    if not with_cycles:
        return False
    if len(with_cycles) < len(keyed):
        raise Refusal(f"{target.name}: only some of {target.data_path(prop)}'s channels have a Cycles modifier; "
                      "rotblend bakes a loop when every rotation channel has one")
    for fc in with_cycles:
        for m in fc.modifiers:
            if m.type == "CYCLES" and {m.mode_before, m.mode_after} - {"REPEAT", "REPEAT_OFFSET", "NONE"}:
                raise Refusal(f"{target.name}: {target.data_path(prop)}[{fc.array_index}] has a Cycles modifier that "
                              f"mirrors ({m.mode_before}, {m.mode_after}); rotblend bakes repeating loops only")
    return True


def plan_target(native, target, options):
    """A Plan, or None where the target has no rotation keys; raises Refusal for what must not bake."""
    anim_data = target.owner.animation_data
    action = anim_data.action if anim_data else None
    if action is None:
        return None
    prop, curves = read.rotation_curves(target, action, anim_data)
    for c, fc in enumerate(curves):
        path = f"{target.data_path(prop)}[{c}]"
        if anim_data.drivers.find(target.data_path(prop), index=c):
            raise Refusal(f"{target.name}: {path} has a driver; rotblend bakes keys only (remove the driver, or "
                          "leave this target out)")
        others = [m.type for m in fc.modifiers if m.type != "CYCLES"] if fc is not None else []
        if others and not options.bake_modifiers:
            raise Refusal(f"{target.name}: {path} has F-curve modifiers ({', '.join(others)}); "
                          "turn on 'Bake Modifiers' to bake through them")
    cyclic = cycles(target, prop, curves)
    keyed = [read.key_frames(fc) for fc in curves if fc is not None and len(fc.keyframe_points)]
    frames = frames_mod.union_of_key_frames(keyed, options.frame_start, options.frame_end)
    if len(frames) == 0:
        return None
    start = frames[0] if options.frame_start is None else options.frame_start
    end = frames[-1] if options.frame_end is None else options.frame_end
    samples = segments.with_keys(frames_mod.sample_frames(start, end, options.step), frames)
    mode = target.rotation_mode
    order = mode if options.target_order and mode in EULER_MODES else options.order
    channels = [(read.key_frames(fc), read.interpolations(fc)) if fc is not None and len(fc.keyframe_points)
                else None for fc in curves]
    path = segments.inside_every_segment(samples, frames, segments.curve_governed(frames, channels))
    first = read.values_at(target, prop, curves, path)  # every key frame among them
    values = first[np.searchsorted(path, frames)]
    check_key_values(target.name, target.data_path(prop), frames, values, mode == "QUATERNION")
    moving = segments.moving_channels(frames, path, first)
    kinds = segments.channel_kinds(frames, channels, moving)
    about_one_axis = segments.one_axis(moving, mode)
    smooth = ~np.isin(kinds, ("constant", "mixed"))
    short = short_turns(target, options)
    path, path_values, path_quats, reading = read_path(native, target, prop, curves, frames, path, first, smooth,
                                                        short)
    at = np.searchsorted(path, samples)
    codes, keep, use_arc, timed_by_blender = segments.plan_segments(kinds, reading, options.timing, about_one_axis)
    key_quats = path_quats[np.searchsorted(path, frames)]
    timing = reading["path_progress"][at]
    if timed_by_blender.any():
        timing = blender_timing(native, target, prop, curves, frames, samples, path, path_values, timed_by_blender,
                               native.scheme_speeds(frames, key_quats, method=options.method, scheme=options.scheme,
                                                    knots=options.knots, order=order, turns=reading["turns"],
                                                    kinds=codes, cyclic=cyclic), cyclic, short)
    # where Blender already plays a segment right, the rebake is its playback; its keys stay only where
    # every keyed channel has a key at both its ends, and the keys alone make that playback (no modifier
    # baked through): elsewhere it is baked, sample by sample
    as_blender = keep.copy()
    shared = np.all([np.isin(frames, kf) for kf, _ in filter(None, channels)], axis=0)
    keep &= shared[:-1] & shared[1:] & (not options.bake_modifiers)
    progress = segments.sample_progress(frames, samples, segments.segment_of(frames, samples),
                                        reading["arc_progress"][at], timing, use_arc, timed_by_blender)
    sample_values = path_values[at]
    return Plan(target, anim_data, action, prop, curves, frames, values, key_quats, samples, sample_values,
                path_quats[at], order, kinds, codes, reading["turns"], progress, keep,
                as_blender, reading["tracked"], cyclic)


def output_actions(plans, in_place):
    """The action each plan writes into: the original (in place) or one copy per original action,
    named after it and assigned to its owners; the original keeps a fake user."""
    out = {}
    for p in plans:
        key = p.action.name_full
        if key not in out:
            if in_place:
                out[key] = p.action
            else:
                copy = p.action.copy()
                copy.name = p.action.name + ".rotblend"
                p.action.use_fake_user = True
                out[key] = copy
        if p.anim_data.action != out[key]:
            fcurves.assign(p.anim_data, out[key])
    return out


def segment_modes(plan, same_channels):
    """Per segment how it is written: its original keys (kept, where the channels stay the same), one
    CONSTANT key (a step), or the samples."""
    return np.where(plan.keep & same_channels, write.KEEP,
                    np.where(plan.kinds == segments.STILL, write.STEP, write.SAMPLES)).astype(object)


def write_plan(native, plan, action, quats, options):
    mode = "QUATERNION" if options.output_mode == "QUATERNION" else plan.target.rotation_mode
    prop = CHANNELS[mode][0]
    same = prop == plan.prop
    target, anim_data = plan.target, plan.anim_data
    key_at = np.searchsorted(plan.samples, plan.key_frames)
    if same:  # the keys as keyed (720 degrees stays 720), the rebake between them continuing from each
        values, signs = native.to_channels(quats, mode, compatible=plan.sample_values[0], key_at=key_at,
                                           key_values=plan.key_values)
    else:
        values, _ = native.to_channels(quats, mode)
        signs = np.ones(len(plan.key_frames))
        for fc in read.rotation_curves(target, action, anim_data, plan.prop)[1]:  # the old channels go,
            if fc is not None:                                                       # in the output action only
                fcurves.remove(action, anim_data, fc)
        target.holder.rotation_mode = "QUATERNION"
    modes = segment_modes(plan, same)
    if (modes == write.KEEP).all() and (signs > 0).all() and not options.bake_modifiers:
        return prop, 0  # Blender already plays every segment right: the curves stay as they are, bit for bit
    path = target.data_path(prop)
    written = 0
    for c in range(values.shape[1]):
        fc = fcurves.find(action, anim_data, path, c)
        if fc is None:
            fc = fcurves.new(action, anim_data, path, c, target.group)
            if plan.cyclic:  # the new channels loop as the old ones did
                fc.modifiers.new("CYCLES")
        if options.bake_modifiers:  # baked through; a Cycles modifier stays: the baked keys loop with it
            for m in [m for m in fc.modifiers if m.type != "CYCLES"]:
                fc.modifiers.remove(m)
        old = write.read_keys(fc if same else None)
        written += write.write_keys(fc, write.rebuilt_keys(old, plan.key_frames, signs, modes, plan.samples,
                                                           values[:, c]))
    return prop, written


def prepare(native, targets, options, report):
    """Plans for every target with rotation keys (the others are listed in report['skipped']).
    Raises Refusal, having changed nothing, where a target must not be baked."""
    options.check()
    if not targets:
        raise Refusal("Nothing to bake: select objects, or pose bones in pose mode")
    plans = []
    for t in targets:
        p = plan_target(native, t, options)
        if p is None:
            report["skipped"].append(t.name)
        else:
            plans.append(p)
    if not plans:
        raise Refusal(f"Nothing to bake: none of the {len(targets)} chosen targets has rotation keys"
                      + (" in the frame range" if options.frame_start is not None else ""))
    if options.in_place:
        for p in plans:
            if p.action.library is not None:
                raise Refusal(f"{p.target.name}: action '{p.action.name}' is linked from {p.action.library.filepath} "
                              "and cannot be edited in place; bake into a new action instead")
    return plans


def _offsets(arrays):
    return np.cumsum([0] + [len(a) for a in arrays])


def resample(native, plans, options):
    """One native call for all plans: the rebaked rotations at each plan's samples, a list of (S, 4)
    arrays. Where Blender already plays a segment right, what it holds is Blender's own playback."""
    offsets = _offsets([p.samples for p in plans])
    q = native.resample_many(
        _offsets([p.key_frames for p in plans]), np.concatenate([p.key_frames for p in plans]),
        np.vstack([p.key_quats for p in plans]), offsets, np.concatenate([p.samples for p in plans]),
        method=options.method, scheme=options.scheme, knots=options.knots, order=[p.order for p in plans],
        turns=np.vstack([p.turns for p in plans]), kinds=np.concatenate([p.kinds for p in plans]),
        progress=np.concatenate([p.progress for p in plans]), cyclic=[p.cyclic for p in plans])
    out = []
    for n, p in enumerate(plans):
        r = q[offsets[n]: offsets[n + 1]]
        seg = segments.segment_of(p.key_frames, p.samples)
        blender = (seg >= 0) & (seg < len(p.key_frames) - 1)
        blender[blender] = p.as_blender[seg[blender]]
        r[blender] = p.blender_quats[blender] / np.linalg.norm(p.blender_quats[blender], axis=1, keepdims=True)
        out.append(r)
    return out


def bake(native, targets, options, progress=None, truth=None):
    """Bakes targets; returns the report. Raises Refusal (having changed nothing) where it must not.
    progress(done) is called after each target is written. truth: compare.key_rotations read before
    the keys were thinned (--rekey): each curve is also measured against it."""
    from . import compare  # the bake's report carries the comparison's summary

    t0 = time.perf_counter()
    report = report_mod.new_report(options, native.__version__)
    plans = prepare(native, targets, options, report)
    baked, metrics = compare.analyse(native, plans, options)  # before any write
    modes = {}  # per owner, the rotation modes the original action was keyed for (the ghost keeps them)
    for p in plans:
        bone = p.target.bone.name if p.target.bone else None
        modes.setdefault(p.anim_data.id_data.name, {})[bone] = p.target.rotation_mode
    actions = output_actions(plans, options.in_place)
    for n, p in enumerate(plans):
        action = actions[p.action.name_full]
        prop, written = write_plan(native, p, action, baked[n], options)
        extra = {"ground_truth": compare.against_truth(native, p, baked[n], truth[p.target.name])} \
            if truth and p.target.name in truth else {}
        report["targets"].append(compare.entry(
            p, metrics[n], written_as=prop, keys_written=int(written), segments=compare.segment_counts(p),
            frames=[float(p.samples[0]), float(p.samples[-1])], original_action=p.action.name, action=action.name,
            **extra))
        if progress:
            progress(n + 1)
    if options.ghost:
        from . import ghost
        owners = {p.anim_data.id_data.name: p for p in plans}.values()
        report["ghosts"] = [ghost.add(p.anim_data.id_data, p.action, modes[p.anim_data.id_data.name]).name
                            for p in owners]
    return report_mod.finish(report, time.perf_counter() - t0)
