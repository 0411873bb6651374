"""What gets baked: objects (their own rotation) and pose bones."""
from dataclasses import dataclass

import bpy

from ..core.options import ORDERS

EULER_MODES = ORDERS  # Blender's Euler rotation modes are named by their orders
# rotation_mode -> (property, number of channels)
CHANNELS = {"QUATERNION": ("rotation_quaternion", 4), "AXIS_ANGLE": ("rotation_axis_angle", 4)}
CHANNELS.update({m: ("rotation_euler", 3) for m in EULER_MODES})
# a custom property on a ghost (ghost.py) and its children: the name of what it is a ghost of; a ghost
# plays the original action for comparison, and is never baked (plan.prepare skips it, saying so)
GHOST = "rotblend_ghost"


@dataclass
class Target:
    owner: bpy.types.Object
    bone: bpy.types.PoseBone | None = None

    @property
    def name(self):
        return f"{self.owner.name}: bone '{self.bone.name}'" if self.bone else self.owner.name

    @property
    def holder(self):
        """The datablock or pose bone whose rotation_* properties are animated."""
        return self.bone if self.bone else self.owner

    @property
    def rotation_mode(self):
        return self.holder.rotation_mode

    @property
    def group(self):
        return self.bone.name if self.bone else "Object Transforms"

    def data_path(self, prop):
        if self.bone:
            return f'pose.bones["{bpy.utils.escape_identifier(self.bone.name)}"].{prop}'
        return prop

    def as_dict(self):
        return {"target": self.name, "object": self.owner.name, "bone": self.bone.name if self.bone else None}


def from_context(context):
    """Pose mode: the selected bones (all bones of the active armature where none is selected);
    otherwise the selected objects, with every bone of a selected armature."""
    targets = []
    if context.mode == "POSE":
        bones = list(context.selected_pose_bones or [])
        if not bones and context.active_object and context.active_object.pose:
            bones = list(context.active_object.pose.bones)
        return [Target(b.id_data, b) for b in bones]
    for ob in context.selected_objects:
        targets.append(Target(ob))
        if ob.pose:
            targets.extend(Target(ob, b) for b in ob.pose.bones)
    return targets


def from_names(objects=None, bones=None, scene=None):
    """For the command line: the named objects (default: every object in the scene), their own
    rotation and their bones (only the named ones where bones are given)."""
    scene = scene or bpy.context.scene
    obs = list(scene.objects)
    if objects:
        by_name = {o.name: o for o in obs}
        unknown = [n for n in objects if n not in by_name]
        if unknown:
            raise KeyError(f"no object named {', '.join(map(repr, unknown))} in the scene "
                           f"(objects: {', '.join(sorted(by_name))})")
        obs = [by_name[n] for n in objects]
    targets = []
    for ob in obs:
        if not bones:
            targets.append(Target(ob))
        if ob.pose:
            targets.extend(Target(ob, b) for b in ob.pose.bones if not bones or b.name in bones)
    if bones:
        found = {t.bone.name for t in targets if t.bone}
        unknown = [n for n in bones if n not in found]
        if unknown:
            raise KeyError(f"no bone named {', '.join(map(repr, unknown))} in the chosen armatures")
    return targets
