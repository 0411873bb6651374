"""The bake options as Blender properties, declared once for the operator and the scene settings
that the panel shows."""
import bpy
from bpy.props import BoolProperty, EnumProperty, FloatProperty

from ..core import options as opts


def _items(d):
    return [(name, name, text) for name, text in d.items()]


def bake_properties():
    return {
        "method": EnumProperty(name="Method", items=_items(opts.METHODS), default="geodesic",
                               description="What is blended between the keys"),
        "scheme": EnumProperty(name="Scheme", items=_items(opts.SCHEMES), default="catmull_rom",
                               description="How the keys are blended"),
        "knots": EnumProperty(name="Knots", items=_items(opts.KNOTS), default="time",
                              description="On which scale the cubic schemes place the keys"),
        "timing": EnumProperty(name="Timing", items=_items(opts.TIMINGS), default="keys",
                               description="Whose timing each key segment keeps"),
        "quaternion_turns": EnumProperty(name="Quat Turns", items=_items(opts.QUATERNION_TURNS), default="short",
                                         description="Which way quaternion targets turn between keys"),
        "order": EnumProperty(name="Order", items=[(o, o, f"Euler order {o}") for o in opts.ORDERS], default="XYZ",
                              description="Euler order for method 'euler' on targets not in an Euler mode"),
        "target_order": BoolProperty(name="Target's Own Order", default=True,
                                     description="Method 'euler': Euler-mode targets blend in their own order"),
        "use_frame_range": BoolProperty(name="Frame Range", default=False,
                                        description="Bake only this range (off: each target's own keys' range)"),
        "frame_start": FloatProperty(name="Start", default=1.0, description="First frame to bake"),
        "frame_end": FloatProperty(name="End", default=250.0, description="Last frame to bake"),
        "step": FloatProperty(name="Step", default=1.0, min=opts.MIN_STEP, soft_max=10.0,
                              description="Frames between baked keys (0.5 for sub-frame keys, e.g. motion blur)"),
        "tolerance": FloatProperty(name="Tolerance", default=0.0, min=0.0, max=opts.MAX_TOLERANCE, soft_max=1.0,
                                   precision=3, step=1,
                                   description="Degrees: write the fewest Bezier keys with which Blender plays the "
                                               "rebake this close at every step (0: a key every step)"),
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
    }


def to_options(p):
    """A core BakeOptions from an operator or the scene settings."""
    return opts.BakeOptions(
        method=p.method, scheme=p.scheme, knots=p.knots, timing=p.timing, quaternion_turns=p.quaternion_turns,
        order=p.order, target_order=p.target_order,
        frame_start=p.frame_start if p.use_frame_range else None,
        frame_end=p.frame_end if p.use_frame_range else None,
        step=p.step, tolerance=p.tolerance, in_place=p.in_place, output_mode=p.output_mode,
        bake_modifiers=p.bake_modifiers, ghost=p.ghost)


class RotblendCompareRow(bpy.types.PropertyGroup):
    """One target of the last comparison, as the panel's table shows it."""
    target: bpy.props.StringProperty()
    max_deviation: FloatProperty(description="Blender's largest deviation from the rebake, degrees")
    frame: FloatProperty(description="Frame of the largest deviation")
    corner_blender: FloatProperty(description="Sharpest corner at a key, Blender: the jump of angular velocity, "
                                              "degrees per frame (0: smooth)")
    corner_rebaked: FloatProperty(description="Sharpest corner at a key, rebaked: the jump of angular velocity, "
                                              "degrees per frame (0: smooth)")
    long_way: bpy.props.IntProperty(description="Key segments where Blender turns the long way")


class RotblendSettings(bpy.types.PropertyGroup):
    __annotations__ = dict(bake_properties(),
                           compare_rows=bpy.props.CollectionProperty(type=RotblendCompareRow))
