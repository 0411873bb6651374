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


def write_json(report, path):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(report, f, indent=1)
        f.write("\n")
