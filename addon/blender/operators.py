"""rotblend.bake and rotblend.compare: small, as operators should be; the work is in bake.py and compare.py."""
import json

import bpy

from ..core import report as report_mod
from ..core.checks import Refusal
from ..core.options import OptionError
from . import bake, compare, properties, targets


def _native():
    from .. import native
    return native.load()


def _write_text(name, report):
    """The report as JSON in the Text datablock `name`, replacing what it held."""
    text = bpy.data.texts.get(name) or bpy.data.texts.new(name)
    text.from_string(json.dumps(report, indent=1))


class ROTBLEND_OT_bake(bpy.types.Operator):
    """Rebake the rotations of the selected objects or pose bones, blended as real rotations"""
    bl_idname = "rotblend.bake"
    bl_label = "Bake Smooth Rotations"
    bl_options = {"REGISTER", "UNDO"}
    __annotations__ = properties.bake_properties()

    @classmethod
    def poll(cls, context):
        if context.mode not in {"OBJECT", "POSE"}:
            cls.poll_message_set("Switch to Object or Pose mode")
            return False
        if context.mode == "POSE" and not (context.active_object and context.active_object.pose):
            cls.poll_message_set("No armature in pose mode")
            return False
        if context.mode == "OBJECT" and not context.selected_objects:
            cls.poll_message_set("Select the objects (or armatures) to bake")
            return False
        return True

    def execute(self, context):
        try:
            native = _native()
        except ImportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        wm = context.window_manager
        chosen = targets.from_context(context)
        wm.progress_begin(0, max(len(chosen), 1))
        try:
            report = bake.bake(native, chosen, properties.to_options(self), progress=wm.progress_update)
        except (Refusal, OptionError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        _write_text("rotblend report", report)
        # a target refused alone: the others are baked, and the refusal shown as a warning
        self.report({"WARNING"} if report.get("refused") else {"INFO"}, report_mod.summary_line(report))
        return {"FINISHED"}


class ROTBLEND_OT_compare(bpy.types.Operator):
    """Compare Blender's own interpolation of the selected rotations with rotblend's, without changing the
    animation: a table in the panel and the full report in the Text 'rotblend compare'"""
    bl_idname = "rotblend.compare"
    bl_label = "Compare with Blender's Interpolation"
    bl_options = {"REGISTER", "UNDO"}
    __annotations__ = properties.bake_properties()

    poll = ROTBLEND_OT_bake.poll

    def execute(self, context):
        try:
            native = _native()
            report = compare.compare(native, targets.from_context(context), properties.to_options(self))
        except (ImportError, Refusal, OptionError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        rows = context.scene.rotblend.compare_rows
        rows.clear()
        for t in report["targets"]:  # worst first
            c, row = t["compare"], rows.add()
            row.target, row.max_deviation, row.frame = t["target"], c["max_deviation_deg"], c["frame_of_max_deviation"]
            row.corner_blender, row.corner_rebaked = c["max_corner_blender"] or 0.0, c["max_corner_rebaked"] or 0.0
            row.long_way = c["long_way_segments"]
        _write_text("rotblend compare", report)
        worst = report["targets"][0]
        self.report({"INFO"}, f"rotblend: compared {len(report['targets'])} targets; worst {worst['target']}: "
                              f"{worst['compare']['max_deviation_deg']:.2f} deg from the rebake")
        return {"FINISHED"}


def draw_compare_table(layout, s, count=8):
    """The last comparison, worst first: a name line and a line per number (the sidebar is narrow)."""
    if not s.compare_rows:
        return
    box = layout.box()
    box.label(text="Blender vs rebaked, worst first", icon="GRAPH")
    for row in list(s.compare_rows)[:count]:
        col = box.column(align=True)
        col.label(text=row.target, icon="BONE_DATA" if "bone" in row.target else "OBJECT_DATA")
        col.label(text=f"{row.max_deviation:.1f}\u00b0 off at frame {row.frame:g}")
        col.label(text=f"corner {row.corner_blender:.1f} \u2192 {row.corner_rebaked:.1f}\u00b0/frame")
        if row.long_way:
            col.label(text=f"{row.long_way} long-way segment{'s' if row.long_way > 1 else ''}", icon="ERROR")
    if len(s.compare_rows) > count:
        box.label(text=f"{len(s.compare_rows) - count} more in Text 'rotblend compare'")


def draw_settings(layout, s):
    layout.use_property_split = True
    layout.use_property_decorate = False
    col = layout.column()
    col.prop(s, "method")
    col.prop(s, "scheme")
    col.prop(s, "knots")
    col.prop(s, "timing")
    col.prop(s, "quaternion_turns")
    if s.method == "euler":
        col.prop(s, "order")
        col.prop(s, "target_order")
    col.prop(s, "step")
    col.prop(s, "tolerance")
    col.prop(s, "use_frame_range")
    if s.use_frame_range:
        sub = col.column(align=True)
        sub.prop(s, "frame_start")
        sub.prop(s, "frame_end")
    col.prop(s, "output_mode")
    col = layout.column(heading="Options")
    col.prop(s, "in_place")
    col.prop(s, "bake_modifiers")
    col.prop(s, "ghost")


def buttons(layout, s):
    """The Bake and Compare buttons, carrying the panel's settings."""
    col = layout.column(align=True)
    col.scale_y = 1.3
    for op_class, icon, text in ((ROTBLEND_OT_bake, "ACTION", "Bake"), (ROTBLEND_OT_compare, "GRAPH", "Compare")):
        op = col.operator(op_class.bl_idname, icon=icon, text=text)
        for name in properties.bake_properties():
            setattr(op, name, getattr(s, name))


def menu_entry(self, context):
    self.layout.operator(ROTBLEND_OT_bake.bl_idname)
    self.layout.operator(ROTBLEND_OT_compare.bl_idname)
