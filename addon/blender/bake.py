"""The bake: read every target, check everything, resample all targets in one native call, write.
Nothing is changed until every target has passed its checks."""
import concurrent.futures
import math
import os
from dataclasses import dataclass

import bpy
import numpy as np

from ..core import frames as frames_mod
from ..core import report as report_mod
from ..core import segments
from ..core.checks import Kept, OverBudget, Refusal, check_key_values
from . import extrapolation, fcurves, read, switch, timing, write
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
    kind_bits: np.ndarray  # (K-1,) per segment what its channels say, as bits (core.segments.kind_bits)
    kinds: np.ndarray  # (K-1,) rotblend.resample's kind codes
    turns: np.ndarray  # (K-1, 3) each segment's turn, from Blender's own path
    progress: np.ndarray  # (S,) Blender's timing where it is kept, else NaN
    keep: np.ndarray  # (K-1,) the segment keeps its original keys: Blender already plays it right
    as_blender: np.ndarray  # (K-1,) the rebake there is Blender's own playback (kept, or baked through)
    tracked: np.ndarray  # (K-1,) its turn is one rotation vector (rotblend.read_playback)
    cyclic: bool  # the keys loop (a Cycles modifier on every rotation channel): the bake loops seamlessly
    span: tuple  # (first, last) index of the keys inside the frame range: the bake writes between them
    muted: list  # per channel: its F-curve is muted (left out of the blend, left as it is)
    beneath: dict  # {channel: [NLA tracks]} whose strips beneath the action animate the channel
    partial: list  # [(from, to)] frames in the range, in segments reaching out of it: left as Blender plays them
    rotation_mode: str  # the target's, as the action was keyed for
    user: object  # what plays the action: the AnimData (the active action) or an NLA strip (fcurves.py)
    fine: object = None  # (S,) bool: samples that are points between the samples, where the played curve is
    #                      checked, not keys of a bake with a key every step (None: there are none)
    velocities: object = None  # (K, 3) where the rebake continues a kept segment's motion (junction_velocities)

    @property
    def sample_count(self):
        """The samples, not counting the points between them (fine)."""
        return int(len(self.samples) - (self.fine.sum() if self.fine is not None else 0))

    @property
    def channel_kinds(self):
        """(K-1,) per segment: hold, constant, linear, curve or mixed (core.segments.channel_kinds)."""
        return segments.kind_names(self.kind_bits)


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


def plan_target(native, target, options, action=None, budget=None, user=None):
    """A Plan for the target's rotation keys in `action` (default: its active action) as `user` plays
    it (default: its AnimData), or None where it has none in the frame range; raises Refusal for what
    must not bake, or where it would take more than `budget` samples."""
    anim_data = target.owner.animation_data
    action = action or (anim_data.action if anim_data else None)
    if action is None:
        return None
    user = user or anim_data
    prop, curves = read.rotation_curves(target, action, user)
    muted = [fc is not None and read.muted(fc) for fc in curves]
    curves = [None if m else fc for fc, m in zip(curves, muted)]  # a muted channel plays its property's value
    for c, fc in enumerate(curves):
        path = f"{target.data_path(prop)}[{c}]"
        if anim_data.drivers.find(target.data_path(prop), index=c):
            raise Refusal(f"{target.name}: {path} has a driver; rotblend bakes keys only (remove the driver, or "
                          "leave this target out)")
        others = [m.type for m in read.baked_modifiers(fc)]
        if others and not options.bake_modifiers:
            raise Refusal(f"{target.name}: {path} has F-curve modifiers ({', '.join(others)}); "
                          "turn on 'Bake Modifiers' to bake through them")
    cyclic = cycles(target, prop, curves)
    channel_values = read.ChannelValues(native, target, prop, curves)  # their keys read once
    keyed = [channel_values.key_frames(c) for c, fc in enumerate(curves)
             if fc is not None and len(fc.keyframe_points)]
    frames, inside, span = frames_mod.in_range(frames_mod.union_of_key_frames(keyed), options.frame_start,
                                             options.frame_end)
    if span is None:
        return None
    if len(frames) < 2:
        raise Kept(f"{target.name}: one rotation key (frame {frames[0]:g}) in action '{action.name}': a hold, "
                   "kept as Blender plays it")
    cyclic &= bool(inside.all())  # a range that cuts the loop leaves its seam as Blender plays it
    origin = frames[span[0]] if options.frame_start is None else options.frame_start
    count = frames_mod.sample_count(origin, frames[0], frames[-1], options.step)
    if budget is not None and count > budget:
        raise OverBudget(f"{target.name}: {count:,} samples (frames {frames[0]:g}-{frames[-1]:g} every {options.step:g}) "
                      f"would pass the budget of {options.max_samples:,} for the bake; use a larger step, fewer "
                      "targets or a larger max_samples")
    samples = segments.with_keys(frames_mod.grid(origin, frames[0], frames[-1], options.step), frames)
    if options.bake_modifiers and inside.all() and any(read.baked_modifiers(fc) for fc in curves):
        # what the modifiers play between the keys is read at every sample, and each sample is a key;
        # each of their segments keeps the kind of the key segment it lies in
        frames, inside, span = samples, np.ones(len(samples) - 1, bool), (0, len(samples) - 1)
    mode = target.rotation_mode
    order = mode if options.target_order and mode in EULER_MODES else options.order
    channels = [(channel_values.key_frames(c), channel_values.interpolations(c))
                if fc is not None and len(fc.keyframe_points) else None for c, fc in enumerate(curves)]
    governed = segments.governing(frames, channels)
    path = segments.inside_every_segment(samples, frames, segments.curve_governed(governed, len(frames) - 1))
    first = channel_values.at(path)  # every key frame among them
    values = first[np.searchsorted(path, frames)]
    check_key_values(target.name, target.data_path(prop), frames, values, mode == "QUATERNION")
    moving = segments.moving_channels(frames, path, first)
    bits = segments.kind_bits(governed, moving)
    about_one_axis = segments.one_axis(segments.turning_channels(moving, governed, values), mode)
    smooth = ~segments.kind_is(bits, "constant") & ~segments.kind_is(bits, "mixed")
    short = timing.short_turns(target, options)
    path, path_values, path_quats, reading = timing.read_path(native, target, channel_values, frames, path, first,
                                                        smooth, short)
    codes, keep, use_arc, timed_by_blender = segments.plan_segments(bits, reading, options.timing, about_one_axis)
    # segments reaching out of the frame range stay as Blender plays them; to the scheme a kept curve
    # there is a neighbour (its key beyond shapes the curve's tangent), a step stays a step
    codes = np.where(~inside & (codes != segments.STILL), segments.LINE, codes).astype(np.int32)
    keep |= ~inside
    use_arc &= inside
    timed_by_blender &= inside
    key_quats = path_quats[np.searchsorted(path, frames)]
    if np.array_equal(key_quats, values):  # quaternion channels as Blender plays them: one array
        key_quats = values
    # where Blender already plays a segment right, the rebake is its playback; its keys stay only where
    # every keyed channel has a key at both its ends, and the keys alone make that playback (no modifier
    # baked through): elsewhere it is baked, sample by sample. A segment with no sample inside (keys a
    # step apart or closer) has nothing for the bake to write between its keys: it stays as Blender plays
    # it, except where a quaternion key is stored with the other sign (Blender's long way, which the
    # rebake mends)
    long_way = short & segments.sign_flips(values)
    shared = np.all([frames_mod.member(frames, kf) for kf, _ in filter(None, channels)], axis=0)
    ends_kept = shared[:-1] & shared[1:] & (not options.bake_modifiers)
    bare = segments.bare_segments(frames, samples) & ends_kept & ~long_way & ~keep
    keep |= bare
    as_blender = keep.copy()
    keep &= ends_kept | ~inside
    # to the scheme a kept curve is a neighbour, as one beyond the range is; where it meets a rebaked
    # curve, the rebake continues its motion
    codes[bare & (codes == segments.CURVE)] = segments.LINE
    timed_by_blender &= ~bare
    speeds = dict(method=options.method, scheme=options.scheme, knots=options.knots, order=order,
                  turns=reading["turns"], kinds=codes, cyclic=cyclic)
    velocities, junction_speeds = timing.junction_velocities(native, target, channel_values, frames, codes,
                                                             as_blender | ~inside, short, key_quats, speeds)
    beneath = read.strip_channels(anim_data, target.data_path(prop), len(curves)) if action == anim_data.action else {}
    alone = [c for c, fc in enumerate(curves) if fc is None and c in beneath]
    if alone and not keep.all():
        c = alone[0]
        raise Refusal(f"{target.name}: {target.data_path(prop)}[{c}] is {'muted' if muted[c] else 'not keyed'} in "
                      f"action '{action.name}', and NLA track '{beneath[c][0]}' beneath animates it: Blender plays "
                      "their channels together, which is no rotation of the action's own to mend; key every rotation "
                      "channel in the action, or mute the track")
    # between the samples of every segment the bake writes, points every 1/16 frame: the curve is read
    # there too, so that the keys written play it at every instant (write.hermite_keys, the fit)
    same = options.output_mode != "QUATERNION" or mode == "QUATERNION"
    modes = modes_of(keep, codes, span, frames, same, options)
    probes = segments.probe_frames(samples, frames, modes == write.SAMPLES)
    at = np.searchsorted(path, samples)
    arc, blender_progress = reading["arc_progress"][at], reading["path_progress"][at]
    # every sample a key: the plan holds their arrays once (a large rig holds them until it is written)
    if np.array_equal(samples, frames):
        samples, sample_values, blender_quats = frames, values, key_quats
    else:
        sample_values, blender_quats = path_values[at], path_quats[at]
    fine = None
    if len(probes):  # Blender's playback there read once: the path's reading has done its work (kinds, turns)
        if budget is not None and len(samples) + len(probes) > budget:
            raise OverBudget(f"{target.name}: {len(samples) + len(probes):,} samples and points between them, where the "
                          f"played curve is checked, would pass the budget of {options.max_samples:,} for the bake; "
                          "use a larger step, fewer targets or a larger max_samples")
        points = frames_mod.union(samples, probes)
        fine = ~frames_mod.member(points, samples)
        probe_values = channel_values.at(probes)
        sample_values = segments.interleaved(fine, sample_values, probe_values)
        blender_quats = segments.interleaved(fine, blender_quats, read.channel_quats(native, mode, probe_values))
        arc, blender_progress = (segments.interleaved(fine, x, np.full(len(probes), np.nan))
                                 for x in (arc, blender_progress))
        samples = points
    # Blender's timing matters at samples inside a segment only: none where keys sit on every sample
    if timed_by_blender.any() and not frames_mod.member(samples, frames).all():
        if fine is not None:  # Blender's path as finely as the timing will be read: one arc length for both
            path, path_values = frames_mod.merged(path, path_values, probes, probe_values)
        blender_progress = timing.blender_timing(
            native, target, channel_values, frames, samples, path, path_values, timed_by_blender,
            native.way_speeds(frames, key_quats, velocities=velocities, **speeds), cyclic, short, junction_speeds,
            long_way)
    progress = segments.sample_progress(frames, samples, segments.segment_of(frames, samples), arc, blender_progress,
                                        use_arc, timed_by_blender)
    return Plan(target, anim_data, action, prop, curves, frames, values, key_quats, samples, sample_values,
                blender_quats, order, bits, codes, reading["turns"], progress, keep,
                as_blender | ~inside, reading["tracked"], cyclic, span, muted, beneath,
                frames_mod.partial_segments(frames, span, options.frame_start, options.frame_end), mode, user, fine,
                velocities)


@dataclass
class Output:
    """What a plan writes: the channels of `prop` in rotation mode `mode`, at the plan's samples."""
    prop: str
    mode: str
    values: np.ndarray  # (S, channels)
    continued: np.ndarray  # (S, channels): where values jump to another branch, the sample continued (to_channels)
    signs: np.ndarray  # (K,) -1 where a quaternion key's sign is flipped to continue the samples before it
    modes: np.ndarray  # (K-1,) per segment how it is written: write.KEEP, STEP, STEPS or SAMPLES
    channels: list  # the channels written (none where Blender already plays every segment right)
    new: list  # of them, those the action did not animate before (the rebake turns them)


MOVES = 1e-7  # radians (or quaternion units): an unkeyed channel the rebake moves more than this is written


def output_of(native, plan, quats, options):
    """The Output of a plan rebaked to quats; raises Refusal (nothing written yet) where writing it
    would change what the bake was not asked to: a muted channel, or one an NLA strip beneath plays."""
    mode = "QUATERNION" if options.output_mode == "QUATERNION" else plan.target.rotation_mode
    prop = CHANNELS[mode][0]
    same = prop == plan.prop
    where = f"{plan.target.name}: {plan.target.data_path(plan.prop)}"
    if not same and plan.beneath:
        c, tracks = next(iter(plan.beneath.items()))
        raise Refusal(f"{where}[{c}] is also played by NLA track '{tracks[0]}' beneath the action, which a switch "
                      "to quaternion rotation would silence; keep the rotation mode (output mode KEEP)")
    if not same:
        switch.refuse_animated_delta(plan.target, plan.anim_data)
    key_at = np.searchsorted(plan.samples, plan.key_frames)
    if same:  # the keys as keyed (720 degrees stays 720), the rebake between them continuing from each
        values, signs, continued = native.to_channels(quats, mode, compatible=plan.sample_values[0], key_at=key_at,
                                                      key_values=plan.key_values,
                                                      reference=plan.sample_values if mode in EULER_MODES else None)
    else:
        values, _, continued = native.to_channels(quats, mode)
        signs = np.ones(len(plan.key_frames))
    if same and mode == "QUATERNION" and plan.as_blender.any():
        # where the rebake is Blender's own playback, its channels as they are (Blender interpolates
        # them, not the unit quaternions of their rotations), with the sign the samples continue on
        seg = np.clip(segments.segment_of(plan.key_frames, plan.samples), 0, len(plan.key_frames) - 2)
        own = plan.as_blender[seg]
        if own.any():
            raw = plan.sample_values[own]
            sign = np.where(np.einsum("ij,ij->i", raw, values[own]) < 0, -1.0, 1.0)
            values[own] = continued[own] = raw * sign[:, None]
    if np.array_equal(continued, values):  # no jump to another branch: one array, held until it is written
        continued = values
    modes = segment_modes(plan, same, options)
    a, b = plan.span
    still = plan.kinds[a:b] == segments.STILL
    if options.tolerance > 0:  # the fit thins the keys of sampled holds to one: those are written
        still &= ~write.sampled_segments(plan.key_frames[a:b + 1], options.step)
    untouched = (modes[a:b] == write.KEEP) | still
    if same and untouched.all() and (signs[a:b + 1] > 0).all() and not options.bake_modifiers:
        # Blender already plays it right (its segments kept, or holding still): nothing changes
        return Output(prop, mode, values, continued, signs, modes, [], [])
    if not same:
        return Output(prop, mode, values, continued, signs, modes, list(range(values.shape[1])), [])
    span = (plan.samples >= plan.key_frames[a]) & (plan.samples <= plan.key_frames[b])
    if options.bake_modifiers and (a, b) != (0, len(plan.key_frames) - 1):
        for c, fc in enumerate(plan.curves):
            others = [m.type for m in read.baked_modifiers(fc)]
            if others:
                raise Refusal(f"{where}[{c}]'s {', '.join(others)} modifier plays outside the frame range too, where "
                              "baking it away would change the curve; bake the whole range, or turn off Bake Modifiers")
    channels, new = [], []
    for c, fc in enumerate(plan.curves):
        if fc is not None:
            channels.append(c)
            continue
        if not (np.abs(values[span, c] - plan.sample_values[span, c]) > MOVES).any():
            continue  # unkeyed (or muted) and the rebake leaves it where it is: not written
        if plan.muted[c]:
            raise Refusal(f"{where}[{c}] is muted, and the rebake of the other channels turns it: unmute it to "
                          "bake it with them, or delete it to bake without it")
        if c in plan.beneath:
            raise Refusal(f"{where}[{c}] is not keyed in action '{plan.action.name}' but played by NLA track "
                          f"'{plan.beneath[c][0]}' beneath; the rebake turns it, and a key there would mask the track")
        channels.append(c)
        new.append(c)
    return Output(prop, mode, values, continued, signs, modes, channels, new)


def _signature(outputs):
    """What an owner's bake of one action writes, to tell which owners can share one copy."""
    return tuple(sorted((p.target.bone.name if p.target.bone else "", o.prop, o.mode, tuple(o.channels),
                         p.key_frames.tobytes(), p.samples.tobytes(), o.values.tobytes(), o.signs.tobytes())
                        for p, o in outputs))


def owner_groups(plans, outputs):
    """[(action, {owner: [plan index]}, [[owner] per group])] per action the plans bake (those with an
    Output): owners of one action whose bakes come out the same form one group; an owner alone is its
    own group, nothing to tell apart."""
    by_action = {}
    for n, (p, o) in enumerate(zip(plans, outputs)):
        if o is not None:
            by_action.setdefault(p.action.name_full, {}).setdefault(p.anim_data.id_data.name, []).append(n)
    out = []
    for owners in by_action.values():
        groups = {}
        for owner, idx in owners.items():
            key = _signature([(plans[n], outputs[n]) for n in idx]) if len(owners) > 1 else None
            groups.setdefault(key, []).append(owner)
        out.append((plans[next(iter(owners.values()))[0]].action, owners, list(groups.values())))
    return out


def in_place_refusals(plans, outputs, in_place):
    """{plan index: Refusal} where a bake in place would put bakes that differ into one action: an
    action can only hold one bake, so every owner of it is refused (output_actions)."""
    if not in_place:
        return {}
    out = {}
    for action, owners, groups in owner_groups(plans, outputs):
        if len(groups) > 1:
            e = Refusal(f"action '{action.name}' is shared by {', '.join(sorted(owners))}, whose bakes differ (their "
                        "rotation modes or rest values do): one action cannot hold them all in place; bake into new "
                        "actions instead")
            out.update({n: e for idx in owners.values() for n in idx})
    return out


def output_actions(plans, outputs, in_place, report):
    """Per plan, the action it is written into, and whether this plan writes it (one plan per target of
    each action and group of owners writes; the others share the result). Each group of owners of one
    action (owner_groups) gets a copy: `<action>.rotblend`, or where they differ (other rotation modes,
    other rest values) `<action>.rotblend.<owner>`. The original keeps a fake user. In place, the
    action itself (in_place_refusals has left one group to each). Lists the copies in
    report['actions']['copies']."""
    into, writes = [None] * len(plans), [False] * len(plans)
    copies = report["actions"].setdefault("copies", [])
    for action, owners, groups in owner_groups(plans, outputs):
        for members in groups:
            if in_place:
                out = action
            else:
                out = action.copy()
                out.name = action.name + ".rotblend" + (f".{members[0]}" if len(groups) > 1 else "")
                action.use_fake_user = True
                copies.append({"action": out.name, "original": action.name, "owners": members})
            for m, owner in enumerate(members):
                for n in owners[owner]:
                    into[n], writes[n] = out, m == 0
                _use(plans[owners[owner][0]].anim_data, action, out)
    return into, writes


def _use(anim_data, action, out):
    """Make anim_data play `out` wherever it played `action`: as its active action, in its NLA strips."""
    if out == action:
        return
    if anim_data.action == action:
        fcurves.assign(anim_data, out)
    for _, strip in read.strips(anim_data, every=True):
        if strip.action == action:
            frames = (strip.frame_start, strip.frame_end, strip.action_frame_start, strip.action_frame_end)
            fcurves.assign(strip, out)
            strip.frame_start, strip.frame_end, strip.action_frame_start, strip.action_frame_end = frames


def segment_modes(plan, same_channels, options):
    """Per segment how the plan is written (modes_of)."""
    return modes_of(plan.keep, plan.kinds, plan.span, plan.key_frames, same_channels, options)


def modes_of(keep, kinds, span, key_frames, same_channels, options):
    """Per segment how it is written: its original keys (kept, where the channels stay the same), one
    CONSTANT key (a step), or the samples (CONSTANT ones for a step baked through modifiers, whose
    playback may not hold still). With a tolerance, kept segments of sampled motion inside the range
    are samples too (of Blender's own playback there), so that the fit thins their keys as well."""
    step = write.STEPS if options.bake_modifiers else write.STEP
    keep = keep.copy()
    if options.tolerance > 0:
        a, b = span
        keep[a:b] &= ~write.sampled_segments(key_frames[a:b + 1], options.step)
    return np.where(keep & same_channels, write.KEEP, np.where(kinds == segments.STILL, step, write.SAMPLES)) \
        .astype(np.int8)


def written_samples(plan, output):
    """The samples of the plan's range that its Output is written at, with their values, the holds
    before jumps (write.with_holds) and which are points between the samples (Plan.fine)."""
    a, b = plan.span
    frames = plan.key_frames[a:b + 1]
    inside = (plan.samples >= frames[0]) & (plan.samples <= frames[-1])
    if inside.all():  # views, not copies: a large rig holds these until it is written
        inside = slice(None)
    samples, values, held = write.with_holds(plan.samples[inside], output.values[inside], output.continued[inside],
                                             frames, output.modes[a:b])
    fine = np.zeros(len(samples), bool)
    if plan.fine is not None:
        fine[~held] = plan.fine[inside]
    return samples, values, held, fine


@dataclass
class Fitted:
    """The keys a plan's Output is written with where it writes samples (fit_of)."""
    keys: dict  # write.fitted_keys' form: the fit's with a tolerance, else a key every step (write.hermite_keys)
    angle: float  # radians: the largest angle at a point between the rebake and the keys' playback
    frame: float  # where it is (a key every step; None for a fit)
    every: dict = None  # with a tolerance: the keys of a key every step, in the same form


def fit_of(native, plan, output, options, sampled=None):
    """The Fitted keys of the plan's Output (over the written samples: `sampled`, or written_samples):
    with a tolerance, the fit's (write.fitted_keys), else a key every step that plays the rebake
    between them too (write.hermite_keys). None where nothing is written, or, without a tolerance, no
    segment from its samples."""
    a, b = plan.span
    if not output.channels or not (options.tolerance > 0 or (output.modes[a:b] == write.SAMPLES).any()):
        return None
    samples, values, held, fine = sampled or written_samples(plan, output)
    frames = plan.key_frames[a:b + 1]
    linear = ((plan.kinds == segments.LINE) & ~plan.as_blender)[a:b]
    every, angle, frame = write.hermite_keys(native, samples, values, output.modes[a:b], linear, frames, output.mode,
                                             fine, held, math.radians(write.SUBFRAME_BOUND) * 0.9)
    if not options.tolerance > 0:
        return Fitted(every, angle, frame)
    # a hair inside the tolerance: Blender realigns ALIGNED handles in single precision. The fit may key
    # what a key every step keys (the points between samples it needed where the curve turns fast)
    fit, fit_angle = write.fitted_keys(native, samples, values, output.modes[a:b], frames, output.mode,
                                       math.radians(options.tolerance) * (1 - 1e-3), options.step, held,
                                       fine & ~every["key"])
    return Fitted(fit, fit_angle, None, every)


def samples_and_fits(native, plans, outputs, options, which=None):
    """Per plan (where `which` is true, default all; None elsewhere): (written_samples, fit_of) of its
    Output. The fits of a bake with a tolerance run on all cores at once: Python threads, each mostly
    inside rotblend.fit_keys, which releases the GIL (numpy and native work alone, nothing of bpy)."""
    which = [True] * len(plans) if which is None else which

    def job(plan, output):
        sampled = written_samples(plan, output)
        return sampled, fit_of(native, plan, output, options, sampled)

    jobs = [(p, o) for p, o, w in zip(plans, outputs, which) if w]
    threads = min(len(jobs), os.cpu_count() or 1) if options.tolerance > 0 else 1
    if threads > 1:
        with concurrent.futures.ThreadPoolExecutor(threads) as pool:
            done = iter([f.result() for f in [pool.submit(job, p, o) for p, o in jobs]])
    else:
        done = iter([job(p, o) for p, o in jobs])
    return [next(done) if w else None for w in which]


def write_plan(native, plan, action, output, options, prepared):
    """Writes the plan's Output into action, with its samples and fit `prepared` (samples_and_fits);
    returns (F-curve points written, modifiers baked away, the report's `fit` for the target with a
    tolerance (keys, keys with a key every step, the largest angle measured), else None; the jumps
    between angle sets held, write.with_holds; the report's `subframe` (played), else None)."""
    target = plan.target
    if output.prop != plan.prop:
        for c, fc in enumerate(read.rotation_curves(target, action, plan.user, plan.prop)[1]):
            if fc is not None and not plan.muted[c]:  # the old channels go (in the output action only);
                fcurves.remove(action, plan.user, fc)  # muted ones stay as they were
    a, b = plan.span
    frames = plan.key_frames[a:b + 1]
    path = target.data_path(output.prop)
    written, baked_away, every_step = 0, [], 0
    (samples, values, held, fine), fitted = prepared
    fit, every = (fitted.keys, fitted.every) if fitted else (None, None)
    layout = write.Layout(frames, output.modes[a:b], samples, fit, held)
    every_step_layout = write.Layout(frames, output.modes[a:b], samples, every, held) if every is not None else None
    pin = plan.span != (0, len(plan.key_frames) - 1)
    for c in output.channels:
        fc = fcurves.find(action, plan.user, path, c)
        if fc is None:
            fc = fcurves.new(action, plan.user, path, c, target.group)
            if plan.cyclic:  # the new channels loop as the old ones did
                fc.modifiers.new("CYCLES")
        ends = extrapolation.slopes(fc) if output.prop == plan.prop else None  # what it played beyond the keys
        if options.bake_modifiers:  # baked through; a Cycles modifier stays: the baked keys loop with it
            for m in read.baked_modifiers(fc):
                baked_away.append({"channel": f"{path}[{c}]", "modifier": m.type,
                                   "frames": [float(frames[0]), float(frames[-1])]})
                fc.modifiers.remove(m)
        old = write.OldKeys(fc if output.prop == plan.prop else None)
        signs = output.signs[a:b + 1]
        written += write.write_keys(fc, write.rebuilt_keys(old, layout, signs, values[:, c], pin_ends=pin,
                                                           fit=write.channel_fit(fit, c)))
        if ends is not None:  # it plays it still: negated beyond a quaternion key written with the other sign
            kps = fc.keyframe_points
            on_span = [abs(kps[i].co.x - f) < 1e-4 for i, f in ((0, frames[0]), (len(kps) - 1, frames[-1]))]
            extrapolation.keep(fc, [e * (s if on else 1.0) for e, s, on in zip(ends, signs[[0, -1]], on_span)])
        if every is not None:
            every_step += len(write.rebuilt_keys(old, every_step_layout, signs, values[:, c], pin_ends=pin,
                                                 fit=write.channel_fit(every, c))["co"])
    if fit is None:
        return written, baked_away, None, int(held.sum()), None
    if every is None:  # a key every step: the placement measured its playback at every point
        return written, baked_away, None, int(held.sum()), {
            "max_angle_deg": round(math.degrees(fitted.angle), 6), "frame": fitted.frame,
            "points_per_frame": segments.SUBFRAMES, "bound_deg": write.SUBFRAME_BOUND}
    # with a tolerance, Blender's own playback of what was written, read back
    played = played_back(native, plan, action, output, samples, values, fine)
    return written, baked_away, {"tolerance_deg": options.tolerance, "keys": int(written),
                                 "keys_every_step": every_step, "max_angle_deg": played["max_angle_deg"],
                                 "frame_of_max": played["frame"],
                                 "fit_angle_deg": round(math.degrees(fitted.angle), 6)}, int(held.sum()), played


def played_back(native, plan, action, output, samples, values, fine):
    """Blender's playback of the curves just written against the rebake, at the written samples and
    the points between them: the keys read back from Blender and played by its own evaluation, modelled
    natively (rotblend.evaluate_fcurve), and at the samples Blender's fcurve.evaluate itself, so that the
    bound is checked apart from the model the keys were chosen with. The report's `subframe`: the
    largest angle (degrees) and its frame."""
    curves = read.rotation_curves(plan.target, action, plan.user, output.prop)[1]
    angles = native.rotation_angles(
        read.channel_quats(native, output.mode, read.values_at(native, plan.target, output.prop, curves, samples)),
        read.channel_quats(native, output.mode, values))
    real = ~fine
    angles[real] = np.maximum(angles[real], native.rotation_angles(
        read.channel_quats(native, output.mode, read.values_at(None, plan.target, output.prop, curves, samples[real])),
        read.channel_quats(native, output.mode, values[real])))
    worst = int(np.argmax(angles))
    return {"max_angle_deg": round(float(np.degrees(angles[worst])), 6), "frame": float(samples[worst]),
            "points_per_frame": segments.SUBFRAMES, "bound_deg": write.SUBFRAME_BOUND}


def actions_of(owner):
    """The owner's actions, each with what plays it (fcurves.py): [(its active action, its AnimData)]
    and [(the action of each of its NLA strips, muted or not, the first strip playing it)]."""
    ad = owner.animation_data
    if ad is None:
        return [], []
    active = [(ad.action, ad)] if ad.action else []
    in_strips = {}
    for _, strip in read.strips(ad, every=True):
        if strip.action != ad.action:
            in_strips.setdefault(strip.action.name_full, (strip.action, strip))
    return active, list(in_strips.values())


IN_A_STRIP = "in an NLA strip, not the active action: --all-actions or --action bakes it"


def chosen_actions(targets, options, report):
    """{owner name: [(action, what plays it)] to bake}: the active action; every one with all_actions;
    the named ones with actions. Lists in report['actions'] what is baked and what is left out, and
    why. Raises Refusal for a named action none of the targets has."""
    out, left_out = {}, []
    for owner in {t.owner.name: t.owner for t in targets}.values():
        active, in_strips = actions_of(owner)
        if options.actions:
            pick = [(a, u) for a, u in active + in_strips if a.name in options.actions]
        else:
            pick = active + in_strips if options.all_actions else active
        out[owner.name] = pick
        left_out += [{"action": a.name, "owner": owner.name,
                      "why": "not named in --action" if options.actions else IN_A_STRIP}
                     for a, u in active + in_strips if (a, u) not in pick]
    picked = {a.name for pick in out.values() for a, _ in pick}
    theirs = picked | {x["action"] for x in left_out}
    missing = [n for n in options.actions if n not in picked]
    if missing:
        raise Refusal(f"no action named {', '.join(map(repr, missing))} on the chosen targets (active or in their NLA "
                      f"strips; theirs: {', '.join(sorted(theirs)) or 'none'})")
    left_out += [{"action": a.name, "owner": None, "why": "not an action of the chosen targets"}
                 for a in bpy.data.actions if a.name not in theirs]
    report["actions"]["left_out"] = left_out
    return out


def prepare(native, targets, options, report):
    """Plans for every target with rotation keys, in each action chosen (the others are listed in
    report['skipped'], with why). A target that must not be baked is refused alone, with why, in
    report['refused']; raises Refusal, having changed nothing, where nothing at all can be baked, or the
    bake as a whole must not be (bad options, a named action none has, the sample budget)."""
    options.check()
    if not targets:
        raise Refusal("Nothing to bake: select objects, or pose bones in pose mode")
    actions = chosen_actions(targets, options, report)
    plans, budget = [], options.max_samples
    in_range = " in the frame range" if options.frame_start is not None or options.frame_end is not None else ""
    for t in targets:
        for action, user in actions[t.owner.name]:
            try:
                p = plan_target(native, t, options, action, budget, user)
            except OverBudget:
                raise
            except Refusal as e:
                refuse(report, t.name, action.name, e)
                continue
            except Kept as e:
                report["skipped"].append({"target": t.name, "action": action.name, "why": "one rotation key"})
                report.setdefault("notes", []).append(str(e))
                continue
            if p is None:
                report["skipped"].append({"target": t.name, "action": action.name,
                                          "why": unbaked_why(t, "no rotation keys" + in_range, report)})
            elif options.in_place and p.action.library is not None:
                e = Refusal(f"{t.name}: action '{p.action.name}' is linked from {p.action.library.filepath} and "
                            "cannot be edited in place; bake into a new action instead")
                refuse(report, t.name, action.name, e)
            else:
                plans.append(p)
                budget -= len(p.samples)
        if not actions[t.owner.name]:
            report["skipped"].append({"target": t.name, "action": None, "why": unbaked_why(t, "no action", report)})
    if not plans:
        nothing_baked(report)
        held = [x for x in report["skipped"] if x["why"] == "one rotation key"]
        strips = sorted({x["action"] for x in report["actions"]["left_out"] if x["why"] == IN_A_STRIP})
        raise Refusal(f"Nothing to bake: none of the {len(targets)} chosen targets has rotation keys{in_range}" +
                      (f" to blend: {len(held)} of them one key alone, a hold Blender already plays" if held else "") +
                      (f" in its active action; actions played in NLA strips only ({', '.join(map(repr, strips))}) "
                       "are left out: all_actions (--all-actions) or --action NAME bakes them" if strips else ""))
    report["actions"]["baked"] = sorted({p.action.name for p in plans})
    report["actions"]["left_out"] += [{"action": a.name, "owner": owner, "why": "no rotation keys of the chosen targets"}
                                      for owner, acts in actions.items() for a, _ in acts
                                      if a.name not in report["actions"]["baked"]]
    return plans


def unbaked_why(target, why, report):
    """Why a target is not baked, with what else turns it: its constraints, the actions of its NLA
    strips that are left out (report['actions']['left_out'])."""
    turned = [c.name for c in target.holder.constraints if not c.mute]
    if turned:
        why += f"; its constraints turn it ({', '.join(turned)}), and follow what they follow, baked or not"
    strips = sorted({x["action"] for x in report["actions"]["left_out"]
                     if x["owner"] == target.owner.name and x["why"] == IN_A_STRIP})
    if strips:
        why += f"; its NLA strips play {', '.join(map(repr, strips))}, left out: all_actions (--all-actions) or " \
               "--action NAME bakes them"
    return why


def refuse(report, target, action, refusal):
    """Lists a target refused alone in report['refused'] (its line in the summary and the notes)."""
    report.setdefault("refused", []).append({"target": target, "action": action, "why": str(refusal)})


def nothing_baked(report):
    """Where every target was refused (report['refused']): raises the first refusal, counting the others."""
    refused = report.get("refused", [])
    if refused:
        more = len(refused) - 1
        counted = f" (and {more} more target{'s' if more > 1 else ''} refused)" if more else ""
        raise Refusal(refused[0]["why"] + counted)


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
        out.append(r)
    return out


def bake(native, targets, options, progress=None, truth=None):
    """Bakes targets; returns the report. Raises Refusal (having changed nothing) where it must not.
    progress(done) is called after each target is written. truth: compare.key_rotations read before
    the keys were thinned (--rekey): each curve is also measured against it."""
    from . import compare  # the bake's report carries the comparison's summary

    phases = report_mod.Phases()
    report = report_mod.new_report(options, native.__version__)
    plans = prepare(native, targets, options, report)
    phases.done("plan")
    baked, pending = compare.analyse(native, plans, options)  # measured while the keys are written
    phases.done("resample")
    outputs = []  # every refusal before any write; a refused target alone is not written
    for p, q in zip(plans, baked):
        try:
            outputs.append(output_of(native, p, q, options))
        except Refusal as e:
            outputs.append(None)
            refuse(report, p.target.name, p.action.name, e)
    for n, e in in_place_refusals(plans, outputs, options.in_place).items():
        outputs[n] = None
        refuse(report, plans[n].target.name, plans[n].action.name, e)
    chosen = [n for n, o in enumerate(outputs) if o is not None]
    if not chosen:
        nothing_baked(report)
    metrics = pending.result()
    plans, baked, outputs, metrics = ([x[n] for n in chosen] for x in (plans, baked, outputs, metrics))
    modes = {}  # per owner, the rotation modes the original action was keyed for (the ghost keeps them)
    for p in plans:
        bone = p.target.bone.name if p.target.bone else None
        modes.setdefault(p.anim_data.id_data.name, {})[bone] = p.rotation_mode
    # a switch to quaternion rotation: the new channels hold their end keys, where the old ones moved on
    extrapolated = [p.target.name for p, o in zip(plans, outputs)
                    if o.prop != p.prop and any(fc is not None and extrapolation.moves(fc) for fc in p.curves)]
    into, writes = output_actions(plans, outputs, options.in_place, report)
    prepared = samples_and_fits(native, plans, outputs, options, writes)  # the fits on all cores, then the writing
    phases.done("outputs")
    entries = []  # per plan, what its line in the report says besides the comparison
    for n, (p, o) in enumerate(zip(plans, outputs)):
        written, baked_away, fitted, held, played = write_plan(native, p, into[n], o, options, prepared[n]) \
            if writes[n] else (0, [], None, 0, None)
        if o.prop != p.prop:  # every owner of the action switches, and keeps what it was keyed in
            switch.to_quaternion(native, p.target, p.rotation_mode)
        extra = {"ground_truth": compare.against_truth(native, p, baked[n], truth[p.target.name])} \
            if truth and p.target.name in truth else {}
        if o.new:
            extra["new_channels"] = [f"{p.target.data_path(o.prop)}[{c}]" for c in o.new]
        if baked_away:
            extra["modifiers_baked"] = baked_away
        if fitted:
            extra["fit"] = fitted
        if played:
            extra["subframe"] = played
        if held:
            extra["jumps_held"] = held
        if o.prop != p.prop:
            extra["original_rotation_mode"] = p.rotation_mode
            if switch.ORIGINAL_DELTA in p.target.holder:
                extra["delta_carried_over"] = True
        if p.partial:
            extra["left_as_blender_plays"] = [list(f) for f in p.partial]
        entries.append(dict(
            written_as=o.prop, keys_written=int(written), keys_after=keys_in(p, into[n], o),
            written_channels=len(o.channels) if writes[n] else 0, segments=compare.segment_counts(p),
            frames=[float(p.key_frames[p.span[0]]), float(p.key_frames[p.span[1]])], original_action=p.action.name,
            action=into[n].name, keys_read=compare.count_keys(p), **extra))
        if progress:
            progress(n + 1)
    phases.done("write")
    report["targets"] = [compare.entry(p, m, **e) for p, m, e in zip(plans, metrics, entries)]
    notes = report.setdefault("notes", [])
    notes += [f"refused alone, nothing written for it: {x['why']}" for x in report.get("refused", [])]
    notes += [f"{name}: its rotation channels extrapolate linearly beyond their keys; its quaternion channels hold "
              "their end keys there (keep the rotation mode, output mode KEEP, to keep that motion)"
              for name in extrapolated]
    for t in report["targets"]:
        for c in t.get("new_channels", []):
            notes.append(f"{t['target']}: {c} was not keyed; the rebake turns it, so it is keyed now")
        if "original_rotation_mode" in t:
            notes.append(f"{t['target']}: now in quaternion rotation; its original action '{t['original_action']}' "
                         f"plays again in rotation mode {t['original_rotation_mode']} (kept in the custom property "
                         f"'{switch.ORIGINAL_MODE}')" + (
                             f"; its delta rotation is now delta_rotation_quaternion's (the value it replaced is kept "
                             f"in '{switch.ORIGINAL_DELTA}')" if t.get("delta_carried_over") else ""))
        if t.get("jumps_held"):
            notes.append(f"{t['target']}: {t['jumps_held']} jump(s) between Euler angle sets, each held by a CONSTANT "
                         "key 0.0125 frame before it (with --output-mode QUATERNION there are none)")
        for a, b in t.get("left_as_blender_plays", []):
            notes.append(f"{t['target']}: frames {a:g}-{b:g} of the range lie in a key segment that reaches out of it, "
                         "and stay as Blender plays them")
    unchanged = [p.target.name for p, o in zip(plans, outputs) if not o.channels]
    if unchanged:
        notes.append(f"{len(unchanged)} of {len(report['targets'])} targets have nothing to mend ("
                     f"{', '.join(unchanged[:3])}{', ...' if len(unchanged) > 3 else ''}): Blender already plays "
                     "their key segments right, or a segment has no sample inside it to bake (keys a step apart or "
                     "closer: a smaller step bakes between them)")
    if not notes:
        del report["notes"]
    if options.ghost:
        from . import ghost
        owners = {}
        for p in plans:  # each owner's active action
            if p.action == p.anim_data.id_data.animation_data.action or p.anim_data.id_data.name not in owners:
                owners[p.anim_data.id_data.name] = p
        report["ghosts"] = [ghost.add(p.anim_data.id_data, p.action, modes[p.anim_data.id_data.name]).name
                            for p in owners.values()]
    phases.done("report")
    return report_mod.finish(report, phases)


def keys_in(plan, action, output):
    """F-curve points of the target's rotation channels in the action after the bake."""
    curves = read.rotation_curves(plan.target, action, plan.user, output.prop)[1]
    return sum(len(fc.keyframe_points) for fc in curves if fc is not None)
