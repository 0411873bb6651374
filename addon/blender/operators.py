"""rotblend.bake and rotblend.compare: small, as operators should be; the work is in bake.py and compare.py."""
import json
import textwrap
import time

import bpy

from ..core import report as report_mod
from ..core import steps
from ..core.checks import Refusal
from ..core import options as opts
from ..core.options import OptionError
from . import bake, compare, properties, table, targets


def _native():
    from .. import native
    return native.load()


def _write_texts(name, report, text):
    """The report in Text datablocks: `name` as a person reads it (text), opened at its first line, and
    `name`.json with every number; each replacing what it held."""
    for n, body in ((name, text), (name + ".json", json.dumps(report, indent=1))):
        t = bpy.data.texts.get(n) or bpy.data.texts.new(n)
        t.from_string(body)
        t.current_line_index = t.current_character = t.select_end_line_index = t.select_end_character = 0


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

    def draw(self, context):
        draw_settings(self.layout, self)

    def execute(self, context):
        """Run from a script or the redo panel: the whole bake at once, the progress bar moving."""
        try:
            native = _native()
        except ImportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        wm = context.window_manager
        wm.progress_begin(0, 100)
        try:
            report = bake.bake(native, targets.from_context(context), properties.to_options(self),
                               progress=lambda *step: wm.progress_update(100 * steps.fraction(*step)))
        except (Refusal, OptionError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        finally:
            wm.progress_end()
        return self.finish(context, report)

    def invoke(self, context, event):
        """Run from the panel or a menu: step by step, with the progress in the status bar, and Esc
        stopping it before anything is written (nothing changed)."""
        try:
            native = _native()
        except ImportError as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        self._steps = bake.bake_steps(native, targets.from_context(context), properties.to_options(self))
        LAST_BAKE.update(steps=[], end=None)
        wm = context.window_manager
        self._timer = wm.event_timer_add(0.02, window=context.window)
        wm.modal_handler_add(self)
        wm.progress_begin(0, 100)
        return {"RUNNING_MODAL"}

    def modal(self, context, event):
        if event.type == "ESC" and event.value == "PRESS":
            self.stop(context)
            self._steps.close()  # before the writing: nothing has changed
            self.report({"WARNING"}, "rotblend: bake stopped; nothing changed")
            return {"CANCELLED"}
        if event.type != "TIMER":
            return {"RUNNING_MODAL"}  # the keys stay as they are read while the bake runs
        deadline = time.monotonic() + 0.1
        try:
            while True:
                step = next(self._steps)
                LAST_BAKE["steps"].append(step)
                if step[0] != "writing" and time.monotonic() > deadline:
                    break  # the writing, once begun, goes on to the end: one step
        except StopIteration as end:
            self.stop(context)
            return self.finish(context, end.value)
        except (Refusal, OptionError, ValueError) as e:
            self.stop(context)
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        except BaseException:  # anything else: the timer and the progress go with it
            self.stop(context)
            raise
        phase, done, total = step
        context.window_manager.progress_update(100 * steps.fraction(*step))
        context.workspace.status_text_set(f"rotblend: {phase} {done} of {total}; Esc stops the bake")
        return {"RUNNING_MODAL"}

    def stop(self, context):
        LAST_BAKE["end"] = time.monotonic()
        context.window_manager.event_timer_remove(self._timer)
        context.window_manager.progress_end()
        context.workspace.status_text_set(None)

    def finish(self, context, report):
        _write_texts("rotblend report", report, report_mod.bake_text(report))
        table.stale(context.scene.rotblend, "baked since")
        # a target refused alone: the others are baked, and the refusal shown as a warning
        self.report({"WARNING"} if report.get("refused") else {"INFO"}, report_mod.summary_line(report))
        return {"FINISHED"}


LAST_BAKE = {"steps": [], "end": None}  # the last bake run from the panel: its steps (phase, done, total), when it
#                                        ended (time.monotonic(); None while it runs)


class ROTBLEND_OT_compare(bpy.types.Operator):
    """Compare Blender's own interpolation of the selected rotations with rotblend's, without changing the
    animation: a table in the panel, the report in the Text 'rotblend compare' (and .json)"""
    bl_idname = "rotblend.compare"
    bl_label = "Compare with Blender's Interpolation"
    bl_options = {"REGISTER", "UNDO"}
    __annotations__ = properties.bake_properties()

    poll = ROTBLEND_OT_bake.poll
    draw = ROTBLEND_OT_bake.draw

    def execute(self, context):
        try:
            native = _native()
            report = compare.compare(native, targets.from_context(context), properties.to_options(self))
        except (ImportError, Refusal, OptionError, ValueError) as e:
            self.report({"ERROR"}, str(e))
            return {"CANCELLED"}
        table.fill(context.scene.rotblend, report)
        _write_texts("rotblend compare", report, report_mod.compare_text(report))
        worst = report["targets"][0]
        self.report({"INFO"}, f"rotblend: compared {len(report['targets'])} targets; worst {worst['target']}: "
                              f"{worst['compare']['max_deviation_deg']:.2f} deg from the rebake")
        return {"FINISHED"}


def draw_path(layout, s):
    layout.prop(s, "method")
    layout.prop(s, "scheme")
    layout.prop(s, "knots")
    if opts.takes_tangents(s.method, s.scheme):
        layout.prop(s, "tangents")
    if s.method == "euler":
        layout.prop(s, "order")
        layout.prop(s, "target_order")


def draw_timing(layout, s):
    layout.prop(s, "timing")
    layout.prop(s, "quaternion_turns")


def draw_keys(layout, s):
    layout.prop(s, "step")
    layout.prop(s, "tolerance")


def draw_smooth(layout, s):
    layout.prop(s, "smooth_filter")
    if s.smooth_filter == "BUTTERWORTH":
        layout.prop(s, "smooth")
        layout.prop(s, "smooth_order")
    elif s.smooth_filter == "GAUSSIAN":
        layout.prop(s, "smooth_sigma")


def draw_range(layout, s):
    layout.prop(s, "use_frame_range")
    col = layout.column(align=True)
    col.active = s.use_frame_range
    col.prop(s, "frame_start")
    col.prop(s, "frame_end")


def draw_output(layout, s):
    layout.prop(s, "bake_actions")
    if s.bake_actions == "NAMED":
        layout.prop_search(s, "action", bpy.data, "actions")
    layout.prop(s, "output_mode")
    col = layout.column(heading="Options")
    col.prop(s, "in_place")
    col.prop(s, "bake_modifiers")
    col.prop(s, "ghost")
    col.prop(s, "strict")


# the options as the sidebar's subpanels and the redo panel show them, in this order
SECTIONS = (("Path", draw_path), ("Timing", draw_timing), ("Keys", draw_keys), ("Smooth", draw_smooth),
            ("Range", draw_range), ("Output", draw_output))


def settings_problem(s):
    """Why these settings cannot bake (core.options' message), or None."""
    try:
        properties.to_options(s).check()
    except OptionError as e:
        return str(e)
    return None


def draw_problem(layout, s):
    """The reason the settings cannot bake, where they cannot; returns it."""
    problem = settings_problem(s)
    if problem:
        box = layout.box()
        box.alert = True
        col = box.column(align=True)
        for n, line in enumerate(textwrap.wrap(problem, 40)):
            col.label(text=line, icon="ERROR" if n == 0 else "BLANK1")
    return problem


def draw_settings(layout, s):
    """Every option in one layout, by section (the operators' redo panel)."""
    layout.use_property_split = True
    layout.use_property_decorate = False
    draw_problem(layout, s)
    for name, draw in SECTIONS:
        layout.label(text=name)
        draw(layout.column(), s)


def buttons(layout, s):
    """The Bake and Compare buttons, carrying the panel's settings (greyed, with the reason, where the
    settings cannot bake)."""
    problem = draw_problem(layout, s)
    col = layout.column(align=True)
    col.enabled = problem is None
    col.scale_y = 1.3
    for op_class, icon, text in ((ROTBLEND_OT_bake, "ACTION", "Bake"), (ROTBLEND_OT_compare, "GRAPH", "Compare")):
        op = col.operator(op_class.bl_idname, icon=icon, text=text)
        for name in properties.bake_properties():
            setattr(op, name, getattr(s, name))


def menu_entry(self, context):
    self.layout.separator()
    self.layout.operator(ROTBLEND_OT_bake.bl_idname)
    self.layout.operator(ROTBLEND_OT_compare.bl_idname)
