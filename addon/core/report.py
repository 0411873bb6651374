"""The bake's report: per target what was read and written, as a dict for JSON and as text."""
import json
import time


def new_report(options, version):
    return {"tool": "rotblend", "version": version, "options": options.as_dict(), "targets": [], "skipped": [],
            "actions": {"baked": [], "left_out": []},
            "totals": {}}


class Phases:
    """Where a bake's or comparison's time goes: seconds per phase, each ended by done(name)."""

    def __init__(self):
        self.start = self.last = time.perf_counter()
        self.seconds = {}

    def done(self, name):
        now = time.perf_counter()
        self.seconds[name] = round(now - self.last, 4)
        self.last = now

    def total(self):
        return self.last - self.start


def finish(report, phases):
    """The report's totals; phases: a Phases whose last phase is done."""
    t = report["targets"]
    report["totals"] = {
        "targets": len(t),
        "keys_read": sum(x["keys_read"] for x in t),
        "keys_written": sum(x["keys_written"] for x in t),
        "keys_after": sum(x.get("keys_after", x["keys_read"]) for x in t),
        "seconds": round(phases.total(), 4),
        "phase_seconds": dict(phases.seconds),
    }
    written = [x["fit"] for x in t if "keys" in x.get("fit", {})]
    if written:  # a bake with a tolerance: the keys it wrote against a key every step, and its largest error
        report["totals"]["fit"] = {"keys": sum(f["keys"] for f in written),
                                   "keys_every_step": sum(f["keys_every_step"] for f in written),
                                   "max_angle_deg": max(f["max_angle_deg"] for f in written),
                                   "tolerance_deg": written[0]["tolerance_deg"]}
    played = [(x["subframe"], x["target"]) for x in t if "subframe" in x]
    if played:  # how far Blender plays the written keys from the rebake, at its worst instant
        worst, who = max(played, key=lambda p: p[0]["max_angle_deg"])
        report["totals"]["subframe"] = {"max_angle_deg": worst["max_angle_deg"], "target": who,
                                        "frame": worst["frame"], "points_per_frame": worst["points_per_frame"]}
    smoothed = [(x["smoothed"], x["target"]) for x in t if x.get("smoothed")]
    if smoothed:  # what smoothing took out: its worst instant, and the jitter of all targets before and after
        worst, who = max(smoothed, key=lambda p: p[0]["max_deg"])
        jitters = [(s["jitter_blender"], s["jitter_rebaked"]) for s, _ in smoothed if s["jitter_blender"] is not None]
        report["totals"]["smoothed"] = {
            "targets": len(smoothed), "max_deg": worst["max_deg"], "target": who, "frame": worst["frame_of_max"],
            "jitter_blender": max((j[0] for j in jitters), default=None),
            "jitter_rebaked": max((j[1] for j in jitters), default=None)}
    fitted = [x["fit"] for x in t if "key_frames" in x.get("fit", {})]
    if fitted:  # a comparison with a tolerance: what the fit alone would write
        report["totals"]["fit"] = {"key_frames": sum(f["key_frames"] for f in fitted),
                                   "samples": sum(f["samples"] for f in fitted),
                                   "fit_angle_deg": max(f["fit_angle_deg"] for f in fitted)}
    return report


def summary_line(report):
    s = report["totals"]
    parts = [f"rotblend: baked {s['targets']} target{'s' if s['targets'] != 1 else ''}, "
             f"{s['keys_read']:,} keys read, {s['keys_written']:,} keys written in {s['seconds']:.2f} s"]
    fit, played = s.get("fit"), s.get("subframe")
    if fit:
        parts.append(f"{fit['keys_every_step']:,} with a key every step, tolerance {fit['tolerance_deg']:g} degrees")
    smoothed = s.get("smoothed")
    if smoothed:
        parts.append(f"smoothed {smoothed['targets']}, moved up to {smoothed['max_deg']:.3g} degrees (worst: "
                     f"{smoothed['target']}, frame {smoothed['frame']:g}), the most jitter "
                     f"{smoothed['jitter_blender']:.3g} -> {smoothed['jitter_rebaked']:.3g} degrees/frame^2")
    if played:
        parts.append(f"Blender plays them within {played['max_angle_deg']:.3g} degrees of the rebake at every "
                     f"1/{played['points_per_frame']} frame (worst: {played['target']}, frame {played['frame']:g})")
    unchanged = sum(1 for x in report["targets"] if "written_channels" in x and not x["written_channels"])
    if unchanged:
        parts.append(f"{unchanged} with nothing to mend (Blender already plays {'it' if unchanged == 1 else 'them'} "
                     "right)")
    if report["skipped"]:
        whys = sorted({x["why"] if isinstance(x, dict) else "no rotation keys" for x in report["skipped"]})
        parts.append(f"{len(report['skipped'])} skipped: {', '.join(whys)}")
    refused = report.get("refused", [])
    if refused:
        parts.append(f"{len(refused)} refused, nothing written for {'it' if len(refused) == 1 else 'them'}: "
                     f"{refused[0]['why']}" + (f" (and {len(refused) - 1} more)" if len(refused) > 1 else ""))
    if report.get("notes"):
        parts.append(f"{len(report['notes'])} note{'s' if len(report['notes']) != 1 else ''} in the report")
    return "; ".join(parts)


def compare_lines(report, count=10):
    """A short table: per target, Blender's worst deviation from the rebake, then what a smaller value
    makes better, Blender's and the rebake's: the sharpest corner at a key the bake changes (a kept
    step's jump is no corner), the largest acceleration inside a segment, the drift during holds;
    Blender's long-way segments, and how many keys and segments the rebake plays rougher than Blender
    where it changes it (compare.rougher). Target names in full."""
    def num(x, width, fmt=".2f"):
        return f"{'-' if x is None else format(x, fmt):>{width}}"
    shown = sorted(report["targets"], key=lambda t: -t["compare"]["max_deviation_deg"])[:count]
    w = max([len(t["target"]) for t in shown] + [36])  # full names: a bone's side is at its end
    lines = [f"{'target':{w}} {'max dev':>8} {'at':>7} {'corner':>7} {'->':>2} {'rebaked':>7} "
             f"{'accel':>7} {'->':>2} {'rebaked':>7} {'hold':>6} {'->':>2} {'rebaked':>7} {'long way':>8} "
             f"{'rougher':>7}",
             f"{'':{w}} {'(deg)':>8} {'(frame)':>7} {'(deg/frame)':>18} {'(deg/frame^2)':>18} {'(drift, deg)':>17}"]
    for t in shown:
        c = t["compare"]
        worse = len(c.get("rougher_corners_at", ())) + len(c.get("rougher_acceleration_at", ()))
        corner = [c.get(f"max_corner_changed_{n}", c[f"max_corner_{n}"]) for n in ("blender", "rebaked")]
        lines.append(f"{t['target']:{w}} {c['max_deviation_deg']:7.2f}d {c['frame_of_max_deviation']:7g} "
                     f"{num(corner[0], 7)} {'->':>2} {num(corner[1], 7)} "
                     f"{num(c['max_acceleration_blender'], 7)} {'->':>2} {num(c['max_acceleration_rebaked'], 7)} "
                     f"{num(c['hold_drift_blender_deg'], 6)} {'->':>2} {num(c['hold_drift_rebaked_deg'], 7)} "
                     f"{c['long_way_segments']:8d} {worse:7d}")
    more = len(report["targets"]) - count
    if more > 0:
        lines.append(f"... and {more} more")
    fits = [t["fit"] for t in report["targets"] if "key_frames" in t.get("fit", {})]
    if fits:
        tolerance = report["options"]["tolerance"]
        lines.append(f"at --tolerance {tolerance:g}: {sum(f['key_frames'] for f in fits):,} key frames where a key "
                     f"every step has {sum(f['samples'] for f in fits):,}, the fitted curves within "
                     f"{max(f['fit_angle_deg'] for f in fits):.3g} degrees of the rebake")
    smoothed = [t for t in report["targets"] if t.get("smoothed")]
    if smoothed:  # what smoothing takes out, per target: the most moved first
        lines += ["", f"{'smoothed':{w}} {'rms':>7} {'max':>7} {'at':>7} {'jitter':>7} {'->':>2} {'after':>7}",
                  f"{'':{w}} {'(deg)':>7} {'(deg)':>7} {'(frame)':>7} {'(deg/frame^2)':>18}"]
        for t in sorted(smoothed, key=lambda t: -t["smoothed"]["max_deg"])[:count]:
            m = t["smoothed"]
            lines.append(f"{t['target']:{w}} {m['rms_deg']:7.3f} {m['max_deg']:7.2f} "
                         f"{num(m['frame_of_max'], 7, 'g')} {num(m['jitter_blender'], 7, '.3f')} {'->':>2} "
                         f"{num(m['jitter_rebaked'], 7, '.3f')}")
    return lines


def bake_text(report):
    """The bake's report as a person reads it: the summary, then per target what changed and what was
    kept, and why; what was refused or skipped; the notes. (The JSON holds every number.)"""
    lines = [summary_line(report), ""]
    for t in report["targets"]:
        seg = t.get("segments", {})
        into = f" into '{t['action']}'" if t.get("action") and t["action"] != t.get("original_action") else " in place"
        if not t.get("written_channels"):
            lines.append(f"{t['target']} ('{t.get('original_action', t.get('action'))}'): nothing to mend, unchanged")
            continue
        lines.append(f"{t['target']} ('{t['original_action']}'{into}): {t['keys_written']:,} keys written, frames "
                     f"{t['frames'][0]:g}-{t['frames'][1]:g}; {seg.get('rebaked_curve', 0)} curve and "
                     f"{seg.get('rebaked_linear', 0)} linear key segments rebaked, {seg.get('kept', 0)} kept as "
                     f"Blender plays them")
        c = t["compare"]
        lines.append(f"    Blender strayed up to {c['max_deviation_deg']:.3g} degrees from the rebake (frame "
                     f"{c['frame_of_max_deviation']:g})" + (f"; {c['long_way_segments']} long way(s) mended"
                                                           if c.get("long_way_segments") else ""))
        rougher = len(c.get("rougher_corners_at", ())) + len(c.get("rougher_acceleration_at", ()))
        if rougher:
            lines.append(f"    warning: plays rougher than Blender at keys {c['rougher_corners_at']} and in the "
                         f"segments from {c['rougher_acceleration_at']}")
    for x in report.get("refused", []):
        lines.append(f"refused: {x['why']}")
    for x in report["skipped"]:
        lines.append(f"skipped: {x['target']}: {x['why']}")
    if report.get("notes"):
        lines += ["", "Notes:"] + [f"- {n}" for n in report["notes"]]
    return "\n".join(lines) + "\n"


def compare_text(report):
    """The comparison as a person reads it: compare_lines, then the notes."""
    lines = compare_lines(report)
    if report.get("notes"):
        lines += ["", "Notes:"] + [f"- {n}" for n in report["notes"]]
    return "\n".join(lines) + "\n"


def write_json(report, path):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
        f.write("\n")
