"""The bake: plan every target (plan.py), resample all of them in one native call (rebake.py, through
compare.analyse, which measures them meanwhile), take their outputs (output.py), fit (fit.py) and
write the keys, and measure what Blender plays of them. Nothing is changed until
every target that is baked has passed its checks; a target refused is refused alone."""
import math

import numpy as np

from ..core import report as report_mod
from ..core import segments, steps
from ..core.checks import Refusal
from . import compare, earlier, extrapolation, fcurves, fit, read, switch, write
from .output import in_place_refusals, output_actions, output_of, owner_groups, writers
from .plan import nothing_baked, prepare_steps, refuse


def write_plan(native, plan, action, output, options, prepared):
    """Writes the plan's Output into action, with its samples and fit `prepared` (fit.samples_and_fits);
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


def bake(native, targets, options, progress=None, truth=None):
    """Bakes targets; returns the report. Raises Refusal (having changed nothing) where it must not.
    progress(phase, done, total) is called after each step (bake_steps). truth: compare.key_rotations
    read before the keys were thinned (--rekey): each curve is also measured against it."""
    return steps.drain(bake_steps(native, targets, options, truth), progress)


def bake_steps(native, targets, options, truth=None):
    """bake, as steps (core.steps): ("reading", ...) per target planned, ("resampling", 1, 1), ("fitting",
    ...) per target fitted, then ("writing", 1, 1) once all is written. Stopped before the writing (the
    generator closed), it has changed nothing; the writing is one step."""
    phases = report_mod.Phases()
    report = report_mod.new_report(options, native.__version__)
    plans = yield from prepare_steps(native, targets, options, report)
    phases.done("plan")
    baked, pending = compare.analyse(native, plans, options)  # measured while the keys are written
    phases.done("resample")
    yield "resampling", 1, 1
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
    if not chosen or options.strict:
        nothing_baked(report, len(chosen) if options.strict else 0)
    metrics = pending.result()
    plans, baked, outputs, metrics = ([x[n] for n in chosen] for x in (plans, baked, outputs, metrics))
    modes = {}  # per owner, the rotation modes the original action was keyed for (the ghost keeps them)
    for p in plans:
        bone = p.target.bone.name if p.target.bone else None
        modes.setdefault(p.anim_data.id_data.name, {})[bone] = p.rotation_mode
    # a switch to quaternion rotation: the new channels hold their end keys, where the old ones moved on
    extrapolated = [p.target.name for p, o in zip(plans, outputs)
                    if o.prop != p.prop and any(fc is not None and extrapolation.moves(fc) for fc in p.curves)]
    # the fits on all cores, then the actions to write into (the first change), and the writing
    groups = owner_groups(plans, outputs)
    writes = writers(plans, groups)
    prepared = yield from fit.fit_steps(native, plans, outputs, options, writes)
    into = output_actions(plans, groups, options.in_place, report)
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
        if options.smoothing:
            extra["smoothed"] = compare.smoothed(native, p, baked[n], options)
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
    for action in {a.name_full: a for a in into}.values():  # what each copy holds as the bake left it
        earlier.seal(action)
    phases.done("write")
    report["targets"] = [compare.entry(p, m, **e) for p, m, e in zip(plans, metrics, entries)]
    notes = report.setdefault("notes", [])
    notes += [f"refused alone, nothing written for it: {x['why']}" for x in report.get("refused", [])]
    notes += [f"'{c['replaces']}' was rotblend's bake of '{c['original']}': baked again from '{c['original']}' into "
              f"'{c['action']}', which replaces it" for c in report["actions"].get("copies", []) if "replaces" in c]
    notes += [f"'{c['beside']}' was rotblend's bake of '{c['original']}': baked again from '{c['original']}' into "
              f"'{c['action']}'; '{c['beside']}' stays, played by others" for c in report["actions"].get("copies", [])
              if "beside" in c]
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
            if p.user == p.anim_data or p.anim_data.id_data.name not in owners:
                owners[p.anim_data.id_data.name] = p
        report["ghosts"] = [ghost.add(p.anim_data.id_data, p.action, modes[p.anim_data.id_data.name]).name
                            for p in owners.values()]
    phases.done("report")
    yield "writing", 1, 1
    return report_mod.finish(report, phases)


def keys_in(plan, action, output):
    """F-curve points of the target's rotation channels in the action after the bake."""
    curves = read.rotation_curves(plan.target, action, plan.user, output.prop)[1]
    return sum(len(fc.keyframe_points) for fc in curves if fc is not None)
