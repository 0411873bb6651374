"""The bake: read every target, check everything, resample all targets in one native call, write.
Nothing is changed until every target has passed its checks."""
import time
from dataclasses import dataclass

import numpy as np

from ..core import frames as frames_mod
from ..core import report as report_mod
from ..core.checks import Refusal, check_key_values
from . import fcurves, read, write
from .targets import EULER_MODES


@dataclass
class Plan:
    target: object
    anim_data: object
    action: object
    prop: str
    curves: list
    key_frames: np.ndarray
    key_quats: np.ndarray  # quaternion mode: Blender's raw channel values (the native module normalizes)
    samples: np.ndarray
    order: str
    first_values: np.ndarray  # Blender's channel values at the first sample: the baked curve starts from them


def channel_quats(native, mode, values):
    """Blender's rotation channel values (N, channels) in rotation mode `mode` as (N, 4) quaternions."""
    if mode == "QUATERNION":
        return values
    if mode == "AXIS_ANGLE":
        return native.axis_angles_to_quats(values)
    return native.eulers_to_quats(values, mode)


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
        if fc is not None and len(fc.modifiers) and not options.bake_modifiers:
            raise Refusal(f"{target.name}: {path} has F-curve modifiers ({', '.join(m.type for m in fc.modifiers)}); "
                          "turn on 'Bake Modifiers' to bake through them")
    keyed = [read.key_frames(fc) for fc in curves if fc is not None and len(fc.keyframe_points)]
    frames = frames_mod.union_of_key_frames(keyed, options.frame_start, options.frame_end)
    if len(frames) == 0:
        return None
    values = read.values_at(target, prop, curves, frames)
    check_key_values(target.name, target.data_path(prop), frames, values, target.rotation_mode == "QUATERNION")
    start = frames[0] if options.frame_start is None else options.frame_start
    end = frames[-1] if options.frame_end is None else options.frame_end
    samples = frames_mod.sample_frames(start, end, options.step)
    mode = target.rotation_mode
    order = mode if options.target_order and mode in EULER_MODES else options.order
    return Plan(target, anim_data, action, prop, curves, frames, channel_quats(native, mode, values), samples, order,
                read.values_at(target, prop, curves, samples[:1])[0])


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


def baked_values(native, plan, quats, output_mode):
    """(property, (S, channels) values) to write, continuous from Blender's own first value."""
    mode = "QUATERNION" if output_mode == "QUATERNION" else plan.target.rotation_mode
    same = mode == plan.target.rotation_mode
    if mode == "QUATERNION":
        return "rotation_quaternion", quats
    if mode == "AXIS_ANGLE":
        return "rotation_axis_angle", native.quats_to_axis_angles(quats, compatible=plan.first_values)
    return "rotation_euler", native.quats_to_eulers(quats, mode, compatible=plan.first_values if same else None)


def write_plan(native, plan, action, quats, options):
    prop, values = baked_values(native, plan, quats, options.output_mode)
    target, anim_data = plan.target, plan.anim_data
    if prop != plan.prop:  # switching to quaternion: the old channels go, in the output action only
        for fc in read.rotation_curves(target, action, anim_data, plan.prop)[1]:
            if fc is not None:
                fcurves.remove(action, anim_data, fc)
        target.holder.rotation_mode = "QUATERNION"
    path = target.data_path(prop)
    start, end = plan.samples[0], plan.samples[-1]
    for c in range(values.shape[1]):
        fc = fcurves.find(action, anim_data, path, c) or fcurves.new(action, anim_data, path, c, target.group)
        if options.bake_modifiers:
            for m in list(fc.modifiers):
                fc.modifiers.remove(m)
        write.replace_keys(fc, plan.samples, values[:, c], start, end)
    return prop, values.shape[1] * len(plan.samples)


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


def resample(native, plans, options, at):
    """One native call for all plans: the rotations at at(plan) frames, a list of (S, 4) arrays."""
    frames = [at(p) for p in plans]
    offsets = _offsets(frames)
    q = native.resample_many(
        _offsets([p.key_frames for p in plans]), np.concatenate([p.key_frames for p in plans]),
        np.vstack([p.key_quats for p in plans]), offsets, np.concatenate(frames), method=options.method,
        scheme=options.scheme, knots=options.knots, order=[p.order for p in plans])
    return [q[offsets[n]: offsets[n + 1]] for n in range(len(plans))]


def bake(native, targets, options, progress=None):
    """Bakes targets; returns the report. Raises Refusal (having changed nothing) where it must not.
    progress(done) is called after each target is written."""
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
        report["targets"].append(compare.entry(
            p, metrics[n], written_as=prop, keys_written=int(written),
            frames=[float(p.samples[0]), float(p.samples[-1])], original_action=p.action.name, action=action.name))
        if progress:
            progress(n + 1)
    if options.ghost:
        from . import ghost
        owners = {p.anim_data.id_data.name: p for p in plans}.values()
        report["ghosts"] = [ghost.add(p.anim_data.id_data, p.action, modes[p.anim_data.id_data.name]).name
                            for p in owners]
    return report_mod.finish(report, time.perf_counter() - t0)
