"""The bake's report: per target what was read and written, as a dict for JSON and as text."""
import json


def new_report(options, version):
    return {"tool": "rotblend", "version": version, "options": options.as_dict(), "targets": [], "skipped": [],
            "totals": {}}


def finish(report, seconds):
    t = report["targets"]
    report["totals"] = {
        "targets": len(t),
        "keys_read": sum(x["keys_read"] for x in t),
        "keys_written": sum(x["keys_written"] for x in t),
        "seconds": round(seconds, 4),
    }
    return report


def summary_line(report):
    s = report["totals"]
    line = (f"rotblend: baked {s['targets']} target{'s' if s['targets'] != 1 else ''}, "
            f"{s['keys_read']:,} keys read, {s['keys_written']:,} keys written in {s['seconds']:.2f} s")
    if report["skipped"]:
        line += f" ({len(report['skipped'])} skipped: no rotation keys)"
    return line


def compare_lines(report, count=10):
    """A short table: per target, Blender's worst deviation from the rebake and the speed variation
    (worst per-segment max/min) before and after."""
    def ratio(x):
        return f"{x:7.2f}"
    lines = [f"{'target':40} {'max dev':>8} {'at':>7} {'speed var':>9} {'->':>2} {'rebaked':>7} "
             f"{'max accel':>9} {'->':>2} {'rebaked':>7} {'long way':>8}",
             f"{'':40} {'(deg)':>8} {'(frame)':>7} {'(max/min in a segment)':>22} {'(deg/frame^2)':>21}"]
    for t in sorted(report["targets"], key=lambda t: -t["compare"]["max_deviation_deg"])[:count]:
        c = t["compare"]
        lines.append(f"{t['target'][:40]:40} {c['max_deviation_deg']:7.2f}d {c['frame_of_max_deviation']:7g} "
                     f"{ratio(c['speed_ratio_blender']):>9} {'->':>2} {ratio(c['speed_ratio_rebaked']):>7} "
                     f"{c['max_acceleration_blender']:9.2f} {'->':>2} {c['max_acceleration_rebaked']:7.2f} "
                     f"{c['long_way_segments']:8d}")
    more = len(report["targets"]) - count
    if more > 0:
        lines.append(f"... and {more} more")
    return lines


def write_json(report, path):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
        f.write("\n")
