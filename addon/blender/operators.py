"""rotblend.bake: small, as operators should be; the work is in bake.py."""
import json

import bpy

from ..core import report as report_mod
from ..core.checks import Refusal
from ..core.options import OptionError
from . import bake, properties, targets


def _native():
    from .. import native
    return native.load()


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
        text = bpy.data.texts.get("rotblend report") or bpy.data.texts.new("rotblend report")
        text.from_string(json.dumps(report, indent=1))
        self.report({"INFO"}, report_mod.summary_line(report))
        return {"FINISHED"}


def draw_settings(layout, s):
    col = layout.column()
    col.prop(s, "method")
    col.prop(s, "scheme")
    col.prop(s, "knots")
    if s.method == "euler":
        col.prop(s, "order")
        col.prop(s, "target_order")
    col.prop(s, "step")
    col.prop(s, "use_frame_range")
    if s.use_frame_range:
        row = col.row(align=True)
        row.prop(s, "frame_start")
        row.prop(s, "frame_end")
    col.prop(s, "output_mode")
    col.prop(s, "in_place")
    col.prop(s, "bake_modifiers")


def bake_button(layout, s):
    op = layout.operator(ROTBLEND_OT_bake.bl_idname, icon="ACTION")
    for name in properties.bake_properties():
        setattr(op, name, getattr(s, name))


def menu_entry(self, context):
    self.layout.operator(ROTBLEND_OT_bake.bl_idname)
