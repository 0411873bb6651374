"""The bake options as Blender properties, declared once for the operator and the scene settings
that the panel shows."""
import math

import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty, IntProperty, StringProperty

from ..core import options as opts


def _items(name, d):
    """An enum's items: each value with its label (core.options.LABELS) and description."""
    return [(value, opts.LABELS[name][value], text) for value, text in d.items()]


def _scene_range(self, context):
    """Turning Frame Range on starts from the scene's frame range."""
    if self.use_frame_range and context is not None and context.scene is not None:
        self.frame_start, self.frame_end = context.scene.frame_start, context.scene.frame_end


SMOOTH_FILTERS = [("NONE", "None", "No smoothing: the keys' rotations as they are"),
                  ("BUTTERWORTH", "Butterworth", "A Butterworth low-pass at a cutoff, run forward and back (no lag)"),
                  ("GAUSSIAN", "Gaussian", "A Gaussian of a width in frames")]

ACTIONS = [("ACTIVE", "Active Action", "Bake each target's active action"),
           ("ALL", "All Actions", "Bake each target's active action and the actions of its NLA strips"),
           ("NAMED", "Named Action", "Bake the action named below, active or in an NLA strip")]


def bake_properties():
    return {
        "method": EnumProperty(name="Method", items=_items("method", opts.METHODS), default="geodesic",
                               description="What is blended between the keys"),
        "scheme": EnumProperty(name="Scheme", items=_items("scheme", opts.SCHEMES), default="catmull_rom",
                               description="How the keys are blended"),
        "knots": EnumProperty(name="Knots", items=_items("knots", opts.KNOTS), default="time",
                              description="On which scale the cubic schemes place the keys"),
        "tangents": EnumProperty(name="Tangents", items=_items("tangents", opts.TANGENTS), default="clamped",
                                 description="How far a key's tangent may carry the curve (Catmull-Rom, Squad)"),
        "timing": EnumProperty(name="Timing", items=_items("timing", opts.TIMINGS), default="keys",
                               description="Whose timing each key segment keeps"),
        "quaternion_turns": EnumProperty(name="Quaternion Turns",
                                         items=_items("quaternion_turns", opts.QUATERNION_TURNS), default="short",
                                         description="Which way quaternion targets turn between keys"),
        "order": EnumProperty(name="Order", items=[(o, o, f"Euler order {o}") for o in opts.ORDERS], default="XYZ",
                              description="Euler order for method 'euler' on targets not in an Euler mode"),
        "target_order": BoolProperty(name="Target's Own Order", default=True,
                                     description="Method 'euler': Euler-mode targets blend in their own order"),
        "use_frame_range": BoolProperty(name="Frame Range", default=False, update=_scene_range,
                                        description="Bake only this range, from the scene's when turned on (off: "
                                                    "each target's own keys' range)"),
        "frame_start": FloatProperty(name="Start", default=1.0, description="First frame to bake"),
        "frame_end": FloatProperty(name="End", default=250.0, description="Last frame to bake"),
        "step": FloatProperty(name="Step", default=1.0, min=opts.MIN_STEP, soft_max=10.0,
                              description="Frames between baked keys (0.5 for sub-frame keys, e.g. motion blur)"),
        # an angle, shown in the scene's rotation units (degrees by default); the bake takes degrees
        "tolerance": FloatProperty(name="Tolerance", default=0.0, min=0.0, max=math.radians(opts.MAX_TOLERANCE),
                                   soft_max=math.radians(1.0), precision=3, step=1, subtype="ANGLE",
                                   description="Write the fewest Bezier keys with which Blender plays the rebake "
                                               "this close at every instant (0: a key every step)"),
        "smooth_filter": EnumProperty(name="Smooth", items=SMOOTH_FILTERS, default="NONE",
                                      description="Smooth captured motion on the rotations themselves, every frame "
                                                  "of the range but steps, holds and its ends"),
        "smooth": FloatProperty(name="Cutoff", default=6.0, min=0.01, soft_max=30.0, precision=2, unit="NONE",
                                description="The Butterworth's cutoff, Hz (below half the keys a second)"),
        "smooth_order": IntProperty(name="Order", default=4, min=min(opts.SMOOTH_ORDERS), max=max(opts.SMOOTH_ORDERS),
                                    description="The Butterworth's order, run forward and back"),
        "smooth_sigma": FloatProperty(name="Width", default=2.0, min=0.01, soft_max=20.0, precision=2,
                                      description="The Gaussian's width (sigma), frames"),
        "in_place": BoolProperty(name="In Place", default=False,
                                 description="Overwrite the original action (off: bake into a copy and keep the "
                                             "original with a fake user)"),
        "output_mode": EnumProperty(name="Output", items=[(k, label, text) for k, (label, text) in
                                                          opts.OUTPUT_MODES.items()], default="KEEP",
                                    description="Rotation mode of the baked channels"),
        "bake_modifiers": BoolProperty(name="Bake Modifiers", default=False,
                                       description="Bake through F-curve modifiers on rotation channels (they are "
                                                   "removed from the baked curves)"),
        "ghost": BoolProperty(name="Ghost", default=False,
                              description="Add a copy of each rig playing the original action, in another color, "
                                          "beside the baked one"),
        "strict": BoolProperty(name="Strict", default=False,
                               description="Bake nothing where one target must be refused (a driver, a modifier; "
                                           "off: bake the others, and say which was refused and why)"),
        "bake_actions": EnumProperty(name="Actions", items=ACTIONS, default="ACTIVE",
                                     description="Which of each target's actions to bake"),
        "action": StringProperty(name="Action", default="",
                                 description="The action to bake, where Actions is Named Action"),
    }


def to_options(p):
    """A core BakeOptions from an operator or the scene settings."""
    return opts.BakeOptions(
        method=p.method, scheme=p.scheme, knots=p.knots, tangents=p.tangents, timing=p.timing,
        quaternion_turns=p.quaternion_turns, order=p.order, target_order=p.target_order,
        frame_start=p.frame_start if p.use_frame_range else None,
        frame_end=p.frame_end if p.use_frame_range else None,
        step=p.step, tolerance=math.degrees(p.tolerance), in_place=p.in_place, output_mode=p.output_mode,
        smooth=p.smooth if p.smooth_filter == "BUTTERWORTH" else 0.0, smooth_order=p.smooth_order,
        smooth_sigma=p.smooth_sigma if p.smooth_filter == "GAUSSIAN" else 0.0,
        bake_modifiers=p.bake_modifiers, ghost=p.ghost, strict=p.strict, all_actions=p.bake_actions == "ALL",
        actions=(p.action,) if p.bake_actions == "NAMED" else ())


class RotblendCompareRow(bpy.types.PropertyGroup):
    """One target of the last comparison, as the panel's table shows it (table.py)."""
    __annotations__ = dict(
        target=StringProperty(description="The target's full name"),
        owner=StringProperty(description="Its object"),
        bone=StringProperty(description="Its bone (empty for an object's own rotation)"),
        action=StringProperty(description="The action compared"),
        max_deviation=FloatProperty(description="Blender's largest deviation from the rebake, degrees"),
        frame=FloatProperty(description="Frame of the largest deviation"),
        corner_blender=FloatProperty(description="Sharpest corner at a key the bake changes, Blender: the jump of "
                                                 "angular velocity, degrees per frame (0: smooth)"),
        corner_rebaked=FloatProperty(description="Sharpest corner at a key the bake changes, rebaked: the jump of "
                                                 "angular velocity, degrees per frame (0: smooth)"),
        acceleration_blender=FloatProperty(description="Largest angular acceleration in a segment, Blender, degrees "
                                                       "per frame^2"),
        acceleration_rebaked=FloatProperty(description="Largest angular acceleration in a segment, rebaked, degrees "
                                                       "per frame^2"),
        rougher=bpy.props.IntProperty(description="Keys and segments where the rebake plays rougher than Blender"),
        steps=bpy.props.IntProperty(description="Steps (CONSTANT keys) kept as keyed"),
        long_way=bpy.props.IntProperty(description="Key segments where Blender turns the long way"),
        unchanged=BoolProperty(description="Blender already plays it right: a bake changes nothing"))


class RotblendSettings(bpy.types.PropertyGroup):
    __annotations__ = dict(
        bake_properties(),
        compare_rows=bpy.props.CollectionProperty(type=RotblendCompareRow),
        compare_actions=StringProperty(description="The actions the last comparison measured, one a line"),
        compare_frames=StringProperty(description="The frames it measured"),
        compare_settings=StringProperty(description="Its settings, in short"),
        compare_options=StringProperty(description="Its settings, all of them (JSON)"),
        compare_when=StringProperty(description="When it was made"),
        compare_file=StringProperty(description="The file it measured"),
        compare_stale=StringProperty(description="Why it is stale, where it is"))
