"""Blender's own interpolation against the rebaked rotations: the metrics come from the native
module; here they are fed with arrays and gathered per target. Changes nothing in the scene."""
import math

import numpy as np

from ..core import frames as frames_mod
from ..core import report as report_mod
from ..core import segments
from ..core.checks import Refusal
from . import fit, output, plan, read, rebake
from .targets import EULER_MODES


def analyse(native, plans, options, all_cores=False):
    """The rebaked rotations at each plan's samples (one native call) and their comparison with
    Blender's curves, started (rotblend.compare_many: checked now, measured by the core's workers
    while the caller goes on, all_cores: each comparison's two curves on two cores; its result() is
    each plan's rotblend.compare dict)."""
    rebaked = rebake.resample(native, plans, options)
    return rebaked, native.compare_many([metrics_case(p, q) for p, q in zip(plans, rebaked)], all_cores)


def smoothed(native, plan, rebaked, options):
    """What a smoothing bake takes out of a target, over its steps (core.smoothing; not the points
    between them): how far it moves Blender's curve (RMS and largest angle, degrees, and the frame of
    the largest), and the jitter of both (rotblend.jitter, degrees per frame^2; what it keeps, a
    step's jump, a hold, left out)."""
    between, kept = rebake.smoothing_points(plan, options)
    at = ~between
    angles = np.degrees(native.rotation_angles(plan.blender_quats[at], rebaked[at]))
    worst = int(np.argmax(angles)) if len(angles) else 0
    out = {"rms_deg": round(float(np.sqrt(np.mean(angles ** 2))), 6) if len(angles) else 0.0,
           "max_deg": round(float(angles[worst]), 6) if len(angles) else 0.0,
           "frame_of_max": float(plan.samples[at][worst]) if len(angles) else None}
    for name, q in (("blender", plan.blender_quats), ("rebaked", rebaked)):
        out[f"jitter_{name}"] = round(math.degrees(native.jitter(plan.samples[at], q[at], kept[at])), 6) \
            if at.sum() >= 3 else None
    return out


def segment_counts(plan):
    """How many key segments the bake kept as Blender plays them, and why, and how many it rebaked."""
    keep = np.asarray(plan.keep, dtype=bool)
    linear = segments.kind_is(plan.kind_bits, "linear")
    starts = plan.key_frames[:-1]
    return {"kept": int(keep.sum()), "rebaked_linear": int((~keep & linear).sum()),
            "rebaked_curve": int((~keep & ~linear).sum()),
            "mixed_at": starts[segments.kind_is(plan.kind_bits, "mixed")].tolist(),
            "untracked_turn_at": starts[~plan.tracked].tolist()}


def count_keys(plan):
    """The F-curve points of the plan's rotation channels now (after an in-place bake, the keys it wrote)."""
    return sum(len(fc.keyframe_points) for fc in plan.curves if fc is not None)


def entry(plan, m, keys_read=None, **extra):
    """A target's line in a report; keys_read: count_keys, where the caller counted them earlier."""
    return dict(plan.target.as_dict(), rotation_mode=plan.rotation_mode, key_frames=int(len(plan.key_frames)),
                keys_read=count_keys(plan) if keys_read is None else keys_read, samples=plan.sample_count,
                points=int(len(plan.samples)),
                **extra, compare=summary(plan, m))


def metrics_case(plan, rebaked):
    """rotblend.compare's arguments for one plan: Blender's curve at the plan's sample frames, as
    Blender evaluates its channels, against `rebaked`."""
    raw = plan.sample_values
    extra = {}
    if plan.rotation_mode == "QUATERNION":
        extra = dict(raw_quats=raw, raw_key_quats=plan.key_quats)
    elif plan.rotation_mode in EULER_MODES:
        extra = dict(raw_eulers=raw)
    return dict(frames=plan.samples, blender_quats=plan.blender_quats, rebaked_quats=rebaked,
                key_frames=plan.key_frames, key_quats=plan.key_quats, blender_at_keys=plan.key_quats,
                rebaked_at_keys=rebaked if plan.samples is plan.key_frames else
                rebaked[np.searchsorted(plan.samples, plan.key_frames)], **extra)


def _worst(values):
    """The largest finite value (None where there is none: no such segment or key)."""
    v = np.asarray(values, float)
    v = v[np.isfinite(v)]
    return round(float(v.max()), 6) if len(v) else None


def linear_only(plan, ratios):
    """Per-segment max/min speed, kept for LINEAR segments only (NaN elsewhere): there constant speed is
    what the keys ask for; elsewhere a speed that varies is the animator's easing (or a mocap elbow
    reversing)."""
    ratios = np.asarray(ratios, dtype=float)
    return np.where(segments.kind_is(plan.kind_bits, "linear")[:len(ratios)], ratios, np.nan)


ROUGHER = 1.05, 0.01  # a rebake is rougher than Blender past this factor and margin (degrees per frame)


def changed_keys(plan):
    """(K,) the keys next to a segment where the rebake changes Blender's playback."""
    changed = ~np.asarray(plan.as_blender, bool)
    at_key = np.zeros(len(plan.key_frames), bool)
    at_key[:-1] |= changed
    at_key[1:] |= changed
    return at_key


def keyed_corners(plan):
    """(K,) the keys between two LINEAR segments: a corner the animator keyed. There the rebake turns
    from one great arc to the next at constant speed, the scheme timed by itself; Blender's corner is
    smaller only because nlerp and linear Euler channels slow down next to the key (the speed swing a
    bake mends), so it is no bar for the rebake's."""
    linear = segments.kind_is(plan.kind_bits, "linear")
    keyed = np.zeros(len(plan.key_frames), bool)
    keyed[1:-1] = linear[:-1] & linear[1:]
    return keyed


def way_ratios(m):
    """(K-1,) per key segment, the rebake's way over Blender's path (the angles each turns through
    inside it; 1 where Blender's stands still)."""
    blender, rebaked = (np.asarray(m[f"speed_{n}"]["segment_way"], float) for n in ("blender", "rebaked"))
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.where(blender > 1e-9, rebaked / blender, 1.0)


def rougher(plan, m):
    """Where the rebake plays rougher than Blender where it changes Blender's playback: the key frames
    whose corner (the turn of the angular velocity across the key, over intervals 1/16 frame long) is
    sharper, but for keyed corners (keyed_corners), and the segments (their first key frame) whose
    largest acceleration is larger. Over a way longer than Blender's path the bar is Blender's
    acceleration scaled by the ratio of the two (way_ratios): the same easing on a longer way
    accelerates as much more, and flattening it to meet Blender's would lose the animator's timing."""
    changed = ~np.asarray(plan.as_blender, bool)
    at_key = changed_keys(plan) & ~keyed_corners(plan)
    factor, margin = ROUGHER
    bar = factor * np.maximum(way_ratios(m), 1.0) * m["speed_blender"]["segment_acceleration"] + margin
    with np.errstate(invalid="ignore"):
        corner = at_key & (np.asarray(m["corners_rebaked"]) > factor * np.asarray(m["corners_blender"]) + margin)
        accel = changed & (m["speed_rebaked"]["segment_acceleration"] > bar)
    return plan.key_frames[corner].tolist(), plan.key_frames[:-1][accel].tolist()


def summary(plan, m):
    """The numbers a person reads first (what the panel's table and the bake report show). Each is
    better smaller, except the deviation, which says how much the bake changes."""
    def r6(x):
        return round(float(x), 6)
    corners_at, segments_at = rougher(plan, m)
    at_key = changed_keys(plan)
    return {
        "max_deviation_deg": r6(m["deviation"]["max"]),
        "frame_of_max_deviation": float(m["deviation"]["frame_of_max"]),
        "mean_deviation_deg": r6(m["deviation"]["mean"]),
        "max_corner_blender": _worst(m["corners_blender"]),
        "max_corner_rebaked": _worst(m["corners_rebaked"]),
        "max_acceleration_blender": r6(np.max(m["speed_blender"]["segment_acceleration"], initial=0.0)),
        "max_acceleration_rebaked": r6(np.max(m["speed_rebaked"]["segment_acceleration"], initial=0.0)),
        # where the bake changes Blender's playback (a kept step's jump is the same in both, and is no corner)
        "max_corner_changed_blender": _worst(np.asarray(m["corners_blender"])[at_key]),
        "max_corner_changed_rebaked": _worst(np.asarray(m["corners_rebaked"])[at_key]),
        "steps_kept": int((segments.kind_is(plan.kind_bits, "constant") & np.asarray(plan.as_blender, bool)).sum()),
        "rougher_corners_at": corners_at,
        "rougher_acceleration_at": segments_at,
        "hold_drift_blender_deg": _worst(m["hold_drift_blender"]),
        "hold_drift_rebaked_deg": _worst(m["hold_drift_rebaked"]),
        "linear_speed_ratio_blender": _worst(linear_only(plan, m["speed_blender"]["segment_ratio"])),
        "linear_speed_ratio_rebaked": _worst(linear_only(plan, m["speed_rebaked"]["segment_ratio"])),
        "key_fidelity_rebaked_max_deg": r6(np.max(m["key_fidelity_rebaked"], initial=0.0)),
        "min_norm": r6(m["min_norm"]) if "min_norm" in m else None,
        "long_way_segments": len(m.get("long_way_segments", ())),
        "euler_jumps": len(m.get("euler_jumps", ())),
    }


def series(plan, m):
    """The per-frame, per-key and per-segment series, for the JSON report and the plot."""
    numbers = {
        "frames": plan.samples,
        "key_frames": plan.key_frames,
        "deviation_deg": m["deviation"]["per_frame"],
        "speed_blender_deg_per_frame": m["speed_blender"]["per_interval"],
        "speed_rebaked_deg_per_frame": m["speed_rebaked"]["per_interval"],
        "linear_speed_ratio_blender": linear_only(plan, m["speed_blender"]["segment_ratio"]),
        "linear_speed_ratio_rebaked": linear_only(plan, m["speed_rebaked"]["segment_ratio"]),
        "turns_blender_deg": m.get("turns_blender", ()),
        "turns_rebaked_deg": m.get("turns_rebaked", ()),
        "hold_drift_blender_deg": m["hold_drift_blender"],
        "hold_drift_rebaked_deg": m["hold_drift_rebaked"],
        "corners_blender_deg_per_frame": m["corners_blender"],
        "corners_rebaked_deg_per_frame": m["corners_rebaked"],
        "segment_acceleration_blender": m["speed_blender"]["segment_acceleration"],
        "segment_acceleration_rebaked": m["speed_rebaked"]["segment_acceleration"],
        "segment_way_blender_deg": m["speed_blender"]["segment_way"],
        "segment_way_rebaked_deg": m["speed_rebaked"]["segment_way"],
        "key_fidelity_blender_deg": m["key_fidelity_blender"],
        "key_fidelity_rebaked_deg": m["key_fidelity_rebaked"],
        "long_way_segments_at": m.get("long_way_segments", ()),
        "euler_jumps_at": m.get("euler_jumps", ()),
    }
    out = {}
    for name, a in numbers.items():  # 6 decimals, None where not finite (whole series of them, often)
        v = np.round(np.asarray(a, dtype=float).reshape(-1), 6)
        bad = ~np.isfinite(v)
        if bad.all():
            out[name] = [None] * len(v)
            continue
        if bad.any():
            v = v.astype(object)
            v[bad] = None
        out[name] = _as_list(v)
    out["segment_kinds"] = _as_list(np.asarray(plan.channel_kinds))
    out["segment_kept"] = np.asarray(plan.keep, dtype=bool).tolist()
    return out


def _as_list(v):
    """v.tolist(); where one value fills it (a hold's drift, the fidelity at keys, a keyed frame's deviation),
    that one Python object repeated: a large rig's series are millions of numbers, each a new object."""
    if len(v) and v.dtype != object:
        bits = v.view(np.uint64) if v.dtype == np.float64 else v  # bits: -0.0 is not 0.0 in the JSON
        if (bits == bits[0]).all():
            return [v[0].item()] * len(v)
    return v.tolist()


def key_rotations(native, targets):
    """Each target's rotation at every frame a rotation channel is keyed at, as Blender plays it:
    {target name: (frames, (K, 4) quaternions)}. Read before --rekey thins the keys, it is the ground
    truth the thinned curves are measured against."""
    out = {}
    for t in targets:
        ad = t.owner.animation_data
        if not ad or not ad.action:
            continue
        prop, curves = read.rotation_curves(t, ad.action, ad)
        keyed = [read.key_frames(fc) for fc in curves if fc is not None and len(fc.keyframe_points)]
        if keyed:
            frames = frames_mod.union_of_key_frames(keyed)
            values = read.values_at(native, t, prop, curves, frames)
            out[t.name] = (frames, read.channel_quats(native, t.rotation_mode, values))
    return out


def against_truth(native, plan, rebaked, truth):
    """Blender's curve and the rebake against the ground truth at its frames among the samples:
    the largest and the mean angle (degrees), and the per-frame angles."""
    frames, quats = truth
    at = np.searchsorted(plan.samples, frames).clip(0, len(plan.samples) - 1)
    on = np.abs(plan.samples[at] - frames) < 1e-6
    out = {"frames": [float(f) for f in frames[on]]}
    for name, curve in (("blender", plan.blender_quats), ("rebaked", rebaked)):
        d = native.compare(frames[on], quats[on], curve[at[on]], frames[on])["deviation"] if on.any() else None
        out[f"{name}_max_deg"] = round(float(d["max"]), 6) if d else None
        out[f"{name}_mean_deg"] = round(float(d["mean"]), 6) if d else None
        out[f"{name}_deg"] = [round(float(x), 6) for x in d["per_frame"]] if d else []
    return out


def fit_entries(native, plans, rebaked, options):
    """Per plan, what a bake with the tolerance would write (the fit alone, nothing written): key
    frames against the samples, and the largest angle of the fitted curve from the rebake (the fit's
    own model of Blender's evaluation); where the bake would refuse the plan, why."""
    outputs = []
    for p, q in zip(plans, rebaked):
        try:
            outputs.append(output.output_of(native, p, q, options))
        except Refusal as e:
            outputs.append(str(e))
    fitted = fit.samples_and_fits(native, plans, outputs, options, [not isinstance(o, str) for o in outputs])
    return [{"refused": o} if isinstance(o, str) else _fit_entry(*f) for o, f in zip(outputs, fitted)]


def _fit_entry(sampled, fitted):
    if fitted is None:  # Blender already plays it right: the bake writes nothing
        return {"key_frames": 0, "samples": 0, "fit_angle_deg": 0.0}
    fine = sampled[3]
    return {"key_frames": int(fitted.keys["key"].sum()), "samples": int((~fine).sum()),
            "fit_angle_deg": round(math.degrees(fitted.angle), 6)}


def compare(native, targets, options, truth=None):
    """The comparison report for these targets, worst (largest deviation) first. truth: key_rotations
    read before the keys were thinned (--rekey): each curve is also measured against it."""
    phases = report_mod.Phases()
    report = report_mod.new_report(options, native.__version__)
    plans = plan.prepare(native, targets, options, report)
    phases.done("plan")
    rebaked, pending = analyse(native, plans, options, all_cores=options.tolerance == 0)  # waited for at once
    phases.done("resample")
    fits = fit_entries(native, plans, rebaked, options) if options.tolerance > 0 else [None] * len(plans)
    for p, q, m, fitted in zip(plans, rebaked, pending.result(), fits):
        extra = {"ground_truth": against_truth(native, p, q, truth[p.target.name])} \
            if truth and p.target.name in truth else {}
        if fitted is not None:
            extra["fit"] = fitted
        if options.smoothing:
            extra["smoothed"] = smoothed(native, p, q, options)
        span = [float(p.key_frames[p.span[0]]), float(p.key_frames[p.span[1]])]
        report["targets"].append(entry(p, m, keys_written=0, action=p.action.name, series=series(p, m), frames=span,
                                       **extra))
    on_keys = [t["target"] for p, t in zip(plans, report["targets"])
               if frames_mod.member(p.samples, p.key_frames).all()]
    notes = report.setdefault("notes", [])
    notes += [f"refused: {x['why']}" for x in report.get("refused", [])]
    if on_keys and not options.smoothing:
        notes.append(f"{len(on_keys)} of {len(plans)} targets have a key on every sampled frame, where both curves "
                     "agree by construction: sample between the keys (step 0.25) to see sub-frame motion (motion "
                     "blur), or thin the keys out (rekey) to see how they blend")
    if not notes:
        del report["notes"]
    report["targets"].sort(key=lambda t: -t["compare"]["max_deviation_deg"])
    phases.done("report")
    return report_mod.finish(report, phases)
