"""The panel's compare table: the last comparison, filled from its report (fill), what it measured (the
actions, frames and settings, and when), marked stale when the keys, the settings or the file change
(the handlers below, and drawing with other settings), drawn with full target names and each number
marked better or worse."""
import json
import time

import bpy

from ..core import options as opts
from . import properties

BETTER, WORSE, SAME = "CHECKMARK", "ERROR", "DOT"


def _options(report):
    """The report's options without those that do not change what a comparison measures."""
    return json.dumps({k: v for k, v in report["options"].items() if k not in ("in_place", "ghost", "strict")},
                      sort_keys=True)


def fill(settings, report):
    """The table of a comparison report (worst first), and what it measured."""
    rows = settings.compare_rows
    rows.clear()
    for t in report["targets"]:
        c, row = t["compare"], rows.add()
        row.target, row.owner, row.bone, row.action = t["target"], t["object"], t["bone"] or "", t["action"]
        row.max_deviation, row.frame = c["max_deviation_deg"], c["frame_of_max_deviation"]
        row.corner_blender = c["max_corner_changed_blender"] or 0.0
        row.corner_rebaked = c["max_corner_changed_rebaked"] or 0.0
        row.acceleration_blender = c["max_acceleration_blender"]
        row.acceleration_rebaked = c["max_acceleration_rebaked"]
        row.rougher = len(c["rougher_corners_at"]) + len(c["rougher_acceleration_at"])
        row.long_way, row.steps = c["long_way_segments"], c["steps_kept"]
        row.unchanged = c["max_deviation_deg"] < 1e-6
    o = report["options"]
    settings.compare_options = _options(report)
    names = {k: opts.LABELS[k][o[k]] for k in ("method", "scheme", "timing", "tangents")}  # as the panel names them
    parts = [f"{names['method']} {names['scheme']}", f"{names['timing']}", f"step {o['step']:g}"]
    if o["tangents"] != "clamped" and opts.takes_tangents(o["method"], o["scheme"]):
        parts.insert(1, f"{names['tangents']} Tangents")  # named where it is not the default
    settings.compare_settings = ", ".join(parts)
    settings.compare_actions = "\n".join(sorted({t["action"] for t in report["targets"]}))
    first = o["frame_start"] if o["frame_start"] is not None else min(t["frames"][0] for t in report["targets"])
    last = o["frame_end"] if o["frame_end"] is not None else max(t["frames"][1] for t in report["targets"])
    settings.compare_frames = f"frames {first:g}-{last:g}"
    settings.compare_when = time.strftime("%H:%M")
    settings.compare_file = bpy.data.filepath
    settings.compare_stale = ""


def stale(settings, why):
    """Marks the table stale, saying why (the first reason stays)."""
    if len(settings.compare_rows) and not settings.compare_stale:
        settings.compare_stale = why


def why_stale(settings):
    """Why the table no longer shows what a comparison would: a reason the handlers kept, other
    settings in the panel, or another file; None where it is current."""
    if settings.compare_stale:
        return settings.compare_stale
    if settings.compare_file != bpy.data.filepath:
        return "another file"
    now = {"options": None}
    try:
        now = _options({"options": properties.to_options(settings).as_dict()})
    except (ValueError, TypeError):
        pass
    if now != settings.compare_options:
        return "the settings changed"
    return None


def _mark(a, b):
    """The icon of a rebake's number `b` against Blender's `a` (smaller is better)."""
    if b < a * 0.95 - 1e-3:
        return BETTER
    if b > a * 1.05 + 1e-2:
        return WORSE
    return SAME


def _numbers(col, name, blender, rebaked):
    """One number as three columns (the sidebar is narrow): its name, Blender's, the rebake's, marked."""
    split = col.split(factor=0.4, align=True)
    split.label(text=name)
    split.label(text=f"{blender:.3g}")
    split.label(text=f"{rebaked:.3g}", icon=_mark(blender, rebaked))


def draw(layout, settings, count=8):
    """The last comparison, worst first: what it measured, and when; grouped by object, each target's
    full name on its own line, then its numbers, Blender's against the rebake's, marked better or worse
    (short lines: the sidebar is narrow; the Text 'rotblend compare' has them all)."""
    rows = list(settings.compare_rows)
    if not rows:
        return
    box = layout.box()
    why = why_stale(settings)
    head = box.column(align=True)
    for action in settings.compare_actions.split("\n")[:3]:
        head.label(text=action, icon="ACTION")
    head.label(text=settings.compare_frames)
    for part in settings.compare_settings.split(", "):
        head.label(text=part)
    head.label(text=f"compared at {settings.compare_when}")
    if why:
        warn = box.column(align=True)
        warn.alert = True
        warn.label(text="Stale: compare again", icon="FILE_REFRESH")
        warn.label(text=why)
    body = box.column()
    body.active = why is None
    split = body.split(factor=0.4, align=True)
    for text in ("worst first", "Blender", "rebake"):
        split.label(text=text)
    owner = None
    for row in rows[:count]:
        if row.owner != owner:
            owner = row.owner
            body.label(text=owner, icon="OUTLINER_OB_ARMATURE" if row.bone else "OBJECT_DATA")
        col = body.column(align=True)
        if row.bone:
            col.label(text=row.bone, icon="BONE_DATA")
        if row.unchanged:
            col.label(text="nothing to mend", icon="CHECKMARK")
            continue
        col.label(text=f"{row.max_deviation:.3g}\u00b0 apart, frame {row.frame:g}")
        _numbers(col, "corner \u00b0/f", row.corner_blender, row.corner_rebaked)
        _numbers(col, "accel. \u00b0/f\u00b2", row.acceleration_blender, row.acceleration_rebaked)
        if row.steps:
            col.label(text=f"{row.steps} step{'s' if row.steps > 1 else ''} kept", icon="IPO_CONSTANT")
        if row.long_way:
            col.label(text=f"{row.long_way} long way{'s' if row.long_way > 1 else ''} mended", icon="CHECKMARK")
        if row.rougher:
            col.label(text=f"rougher at {row.rougher}", icon="ERROR")
    if len(rows) > count:
        box.label(text=f"{len(rows) - count} more in Text 'rotblend compare'")


@bpy.app.handlers.persistent
def _keys_changed(scene, depsgraph):
    settings = getattr(scene, "rotblend", None)
    if settings is None or not len(settings.compare_rows) or settings.compare_stale:
        return
    actions = set(settings.compare_actions.split("\n"))
    for u in depsgraph.updates:
        if isinstance(u.id, bpy.types.Action) and u.id.name in actions:
            settings.compare_stale = f"the keys of '{u.id.name}' changed"
            return


def _every_table(why):
    for s in bpy.data.scenes:
        if getattr(s, "rotblend", None) is not None:
            stale(s.rotblend, why)


@bpy.app.handlers.persistent
def _undone(*_):
    _every_table("undo or redo since")


@bpy.app.handlers.persistent
def _loaded(*_):
    _every_table("measured before the file was opened")


HANDLERS = (("depsgraph_update_post", _keys_changed), ("undo_post", _undone), ("redo_post", _undone),
            ("load_post", _loaded))


def register():
    for name, fn in HANDLERS:
        getattr(bpy.app.handlers, name).append(fn)


def unregister():
    for name, fn in HANDLERS:
        if fn in getattr(bpy.app.handlers, name):
            getattr(bpy.app.handlers, name).remove(fn)
