"""The plan of a bake: which targets and actions it bakes (prepare), and per target what Blender
plays and what the bake will do with each key segment (plan_target): its kind, turn, timing, whether it
is kept, the samples and the points between them where the played curve is checked. A target that must
not be baked is refused alone (refuse); nothing is changed here."""
from dataclasses import dataclass

import bpy
import numpy as np

from ..core import frames as frames_mod
from ..core import segments, steps
from ..core.checks import Kept, OverBudget, Refusal, check_key_values
from ..core.options import OptionError
from . import earlier, read, timing
from .targets import EULER_MODES, GHOST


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
    replaces: object = None  # the earlier rotblend copy of `action` that `user` plays, which the bake replaces
    origin: float = 0.0  # the frame the steps count from: the samples are origin + n * step, and the keys
    fps: float = 24.0  # the scene's frames a second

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
    prop, curves, muted = bakeable_curves(target, action, user, options)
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
        raise OverBudget(f"{target.name}: {count:,} samples (frames {frames[0]:g}-{frames[-1]:g} every "
                         f"{options.step:g}) would pass the budget of {options.max_samples:,} for the bake; use a "
                         "larger step, fewer targets or a larger max_samples")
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
    if options.smoothing:  # smoothed: every segment that moves, but a step and one its channels disagree on
        keep &= segments.kind_is(bits, "hold") | segments.kind_is(bits, "constant") | \
            segments.kind_is(bits, "mixed") | ~inside
        as_blender &= keep  # each rebaked, then smoothed
    # to the scheme a kept curve is a neighbour, as one beyond the range is; where it meets a rebaked
    # curve, the rebake continues its motion
    codes[bare & (codes == segments.CURVE)] = segments.LINE
    timed_by_blender &= ~bare
    speeds = dict(method=options.method, scheme=options.scheme, knots=options.knots, tangents=options.tangents,
                  order=order, turns=reading["turns"], kinds=codes, cyclic=cyclic)
    velocities, junction_speeds = timing.junction_velocities(native, target, channel_values, frames, codes,
                                                             as_blender | ~inside, short, key_quats, speeds)
    beneath = read.strip_channels(anim_data, target.data_path(prop), len(curves)) if user == anim_data else {}
    if not keep.all():
        refuse_shared_channels(target, prop, action, curves, muted, beneath)
    # between the samples of every segment the bake writes, points every 1/16 frame: the curve is read
    # there too, so that the keys written play it at every instant (write.hermite_keys, the fit)
    same = options.output_mode != "QUATERNION" or mode == "QUATERNION"
    modes = modes_of(keep, codes, span, frames, same, options)
    probes = segments.probe_frames(samples, frames, modes == segments.SAMPLES)
    at = np.searchsorted(path, samples)
    arc, blender_progress = reading["arc_progress"][at], reading["path_progress"][at]
    # every sample a key: the plan holds their arrays once (a large rig holds them until it is written)
    if np.array_equal(samples, frames):
        samples, sample_values, blender_quats = frames, values, key_quats
    else:
        sample_values, blender_quats = path_values[at], path_quats[at]
    fine = probe_values = None
    if len(probes):  # Blender's playback there read once: the path's reading has done its work (kinds, turns)
        if budget is not None and len(samples) + len(probes) > budget:
            raise OverBudget(f"{target.name}: {len(samples) + len(probes):,} samples and points between them, "
                          f"where the played curve is checked, would pass the budget of {options.max_samples:,} for "
                          "the bake; use a larger step, fewer targets or a larger max_samples")
        probe_values = channel_values.at(probes)
        samples, fine, sample_values, blender_quats, arc, blender_progress = with_probes(
            native, mode, samples, probes, probe_values, sample_values, blender_quats, arc, blender_progress)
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
                velocities, origin=origin, fps=frame_rate(bpy.context.scene))


def frame_rate(scene):
    """The scene's frames a second."""
    return scene.render.fps / scene.render.fps_base


def bakeable_curves(target, action, user, options):
    """The target's rotation property in `action` as `user` plays it, its channels' F-curves (None for
    one not keyed or muted: it plays its property's value) and which are muted; raises Refusal for a
    channel with a driver, or with F-curve modifiers unless the bake bakes through them."""
    prop, curves = read.rotation_curves(target, action, user)
    muted = [fc is not None and read.muted(fc) for fc in curves]
    curves = [None if m else fc for fc, m in zip(curves, muted)]
    drivers = target.owner.animation_data.drivers
    for c, fc in enumerate(curves):
        path = f"{target.data_path(prop)}[{c}]"
        if drivers.find(target.data_path(prop), index=c):
            raise Refusal(f"{target.name}: {path} has a driver; rotblend bakes keys only (remove the driver, or "
                          "leave this target out)")
        others = [m.type for m in read.baked_modifiers(fc)]
        if others and not options.bake_modifiers:
            raise Refusal(f"{target.name}: {path} has F-curve modifiers ({', '.join(others)}); "
                          "turn on 'Bake Modifiers' to bake through them")
    return prop, curves, muted


def refuse_shared_channels(target, prop, action, curves, muted, beneath):
    """Refusal where a channel the action leaves out (not keyed, or muted) is animated by an NLA track
    beneath (`beneath`, read.strip_channels): Blender plays the two together, no rotation of the
    action's own."""
    alone = [c for c, fc in enumerate(curves) if fc is None and c in beneath]
    if alone:
        c = alone[0]
        raise Refusal(f"{target.name}: {target.data_path(prop)}[{c}] is {'muted' if muted[c] else 'not keyed'} in "
                      f"action '{action.name}', and NLA track '{beneath[c][0]}' beneath animates it: Blender plays "
                      "their channels together, which is no rotation of the action's own to mend; key every rotation "
                      "channel in the action, or mute the track")


def with_probes(native, mode, samples, probes, probe_values, values, quats, arc, progress):
    """The samples with the points between them (`probes`, where the played curve is checked) merged
    in: (points, which are probes, and each of values, quaternions, arc and Blender's progress there;
    the last two unknown, NaN, at the probes)."""
    points = frames_mod.union(samples, probes)
    fine = ~frames_mod.member(points, samples)
    values = segments.interleaved(fine, values, probe_values)
    quats = segments.interleaved(fine, quats, read.channel_quats(native, mode, probe_values))
    arc, progress = (segments.interleaved(fine, x, np.full(len(probes), np.nan)) for x in (arc, progress))
    return points, fine, values, quats, arc, progress


def segment_modes(plan, same_channels, options):
    """Per segment how the plan is written (modes_of)."""
    return modes_of(plan.keep, plan.kinds, plan.span, plan.key_frames, same_channels, options)


def modes_of(keep, kinds, span, key_frames, same_channels, options):
    """Per segment how it is written: its original keys (kept, where the channels stay the same), one
    CONSTANT key (a step), or the samples (CONSTANT ones for a step baked through modifiers, whose
    playback may not hold still). With a tolerance, kept segments of sampled motion inside the range
    are samples too (of Blender's own playback there), so that the fit thins their keys as well."""
    step = segments.STEPS if options.bake_modifiers else segments.STEP
    keep = keep.copy()
    if options.tolerance > 0:
        a, b = span
        keep[a:b] &= ~segments.sampled_segments(key_frames[a:b + 1], options.step)
    return np.where(keep & same_channels, segments.KEEP, np.where(kinds == segments.STILL, step, segments.SAMPLES)) \
        .astype(np.int8)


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
        if options.actions:  # an earlier bake's copy is named by its source's name too
            pick = [(a, u) for a, u in active + in_strips
                    if a.name in options.actions or getattr(earlier.source_of(a), "name", None) in options.actions]
        else:
            pick = active + in_strips if options.all_actions else active
        out[owner.name] = pick
        left_out += [{"action": a.name, "owner": owner.name,
                      "why": "not named in --action" if options.actions else IN_A_STRIP}
                     for a, u in active + in_strips if (a, u) not in pick]
    picked = {a.name for pick in out.values() for a, _ in pick}
    picked |= {earlier.source_of(a).name for pick in out.values() for a, _ in pick if earlier.source_of(a)}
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
    return steps.drain(prepare_steps(native, targets, options, report))


def prepare_steps(native, targets, options, report):
    """prepare, as steps (core.steps): ("reading", targets read, targets) after each target."""
    options.check()
    if not targets:
        raise Refusal("Nothing to bake: select objects, or pose bones in pose mode")
    fps = frame_rate(bpy.context.scene)
    if options.smooth > 0 and options.smooth >= fps / (2 * options.step):
        raise OptionError(f"smooth: {options.smooth:g} Hz is at or above the Nyquist frequency, "
                          f"{fps / (2 * options.step):g} Hz, of a key every {options.step:g} frames at the scene's "
                          f"{fps:g} fps")
    actions = chosen_actions(targets, options, report)
    plans, budget = [], options.max_samples
    in_range = " in the frame range" if options.frame_start is not None or options.frame_end is not None else ""
    rigs = {t.owner.name for t in targets if t.bone is not None}
    edits = {}  # per earlier copy, whether it was edited since its bake
    for n, t in enumerate(targets):
        if GHOST in t.owner:  # it plays the original action, for comparison: never baked
            report["skipped"].append({"target": t.name, "action": None,
                                      "why": f"a ghost of '{t.owner[GHOST]}', which plays its original action"})
            continue
        for action, user in actions[t.owner.name]:
            try:
                source, replaces = earlier_bake(t, action, options, edits)
                p = plan_target(native, t, options, source, budget, user)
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
                if t.bone is None and t.owner.name in rigs:
                    continue  # an armature's object, its bones the targets: nothing to say of it
                report["skipped"].append({"target": t.name, "action": action.name,
                                          "why": unbaked_why(t, "no rotation keys" + in_range, report)})
            elif options.in_place and p.action.library is not None:
                e = Refusal(f"{t.name}: action '{p.action.name}' is linked from {p.action.library.filepath} and "
                            "cannot be edited in place; bake into a new action instead")
                refuse(report, t.name, action.name, e)
            else:
                p.replaces = replaces
                plans.append(p)
                budget -= len(p.samples)
        if not actions[t.owner.name]:
            report["skipped"].append({"target": t.name, "action": None, "why": unbaked_why(t, "no action", report)})
        yield "reading", n + 1, len(targets)
    if not plans:
        nothing_baked(report)
        held = [x for x in report["skipped"] if x["why"] == "one rotation key"]
        strips = sorted({x["action"] for x in report["actions"]["left_out"] if x["why"] == IN_A_STRIP})
        raise Refusal(f"Nothing to bake: none of the {len(targets)} chosen targets has rotation keys{in_range}" +
                      (f" to blend: {len(held)} of them one key alone, a hold Blender already plays" if held else "") +
                      (f" in its active action; actions played in NLA strips only ({', '.join(map(repr, strips))}) "
                       "are left out: all_actions (--all-actions) or --action NAME bakes them" if strips else ""))
    report["actions"]["baked"] = sorted({p.action.name for p in plans})
    replaced = {p.replaces.name for p in plans if p.replaces is not None}
    why = "no rotation keys of the chosen targets"
    report["actions"]["left_out"] += [{"action": a.name, "owner": owner, "why": why}
                                      for owner, acts in actions.items() for a, _ in acts
                                      if a.name not in report["actions"]["baked"] and a.name not in replaced]
    return plans


def earlier_bake(target, action, options, edits):
    """(the action to bake, the earlier copy it replaces or None) for an action the target plays: an
    earlier rotblend copy (earlier.py) bakes its source again, unless its keys were edited since: then
    they are the animator's, baked in place when asked, else refused (the copy is never replaced
    unasked). edits: {copy name: edited}, each copy's keys read once."""
    source = earlier.source_of(action)
    if source is None:
        return action, None
    if action.name_full not in edits:
        edits[action.name_full] = earlier.edited(action)
    if not edits[action.name_full]:
        return source, action
    if options.in_place:
        return action, None
    raise Refusal(f"{target.name}: action '{action.name}' is rotblend's bake of '{source.name}', edited since: its "
                  f"keys are yours now; bake it in place to smooth them, or play '{source.name}' to bake that afresh")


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


def nothing_baked(report, others=0):
    """Where every target was refused (report['refused']), or some and the bake is strict (`others`
    targets could be baked): raises the first refusal, counting the others."""
    refused = report.get("refused", [])
    if refused:
        more = len(refused) - 1
        counted = f" (and {more} more target{'s' if more > 1 else ''} refused)" if more else ""
        strict = f"; strict: nothing baked (without strict the other {others} {'is' if others == 1 else 'are'} " \
                 "baked)" if others else ""
        raise Refusal(refused[0]["why"] + counted + strict)
