"""A ghost: a copy of a rig or object that plays the original action, drawn in another color beside
the baked one, so that both can be scrubbed together. The rig's child objects (a character's meshes)
come along, deformed or carried by the ghost, in an orange material of their own."""
import bpy

from . import fcurves
from .targets import GHOST

COLOR = (1.0, 0.35, 0.1, 1.0)
MATERIAL = "rotblend ghost"


def add(owner, original_action, modes):
    """modes: {bone name, or None for the object itself: the rotation mode the original action was keyed
    for}, since a bake may have switched the rig to quaternions. A ghost the owner has already (an
    earlier bake's) plays it: a bake again never adds a second one."""
    ghost = next((o for o in bpy.data.objects if o.get(GHOST) == owner.name and o.type == owner.type
                  and o.animation_data is not None), None) or _new(owner)
    for bone, mode in modes.items():
        (ghost.pose.bones[bone] if bone else ghost).rotation_mode = mode
    fcurves.assign(ghost.animation_data, original_action)
    ghost.select_set(False)
    return ghost


def _new(owner):
    """A new ghost of owner, with its children, beside it and in its own color."""
    ghost = _copy(owner, owner.users_collection)
    ghost.name = owner.name + ".original"
    ghost[GHOST] = owner.name
    if ghost.animation_data is None:
        ghost.animation_data_create()
    # beside the original: delta transforms add to whatever the action animates
    width = max(max(owner.dimensions), max((max(c.dimensions) for c in owner.children), default=0.0), 1.0)
    ghost.delta_location = (owner.delta_location[0] + 1.2 * width, owner.delta_location[1], owner.delta_location[2])
    ghost.color = COLOR
    if ghost.type == "ARMATURE":
        ghost.data.display_type = "STICK"
        _color_bones(ghost)
    else:
        _paint(ghost)
    for child in owner.children:
        c = _copy(child, child.users_collection)
        c.name = child.name + ".original"
        c[GHOST] = child.name
        c.parent = ghost
        c.matrix_parent_inverse = child.matrix_parent_inverse
        for m in c.modifiers:
            if m.type == "ARMATURE" and m.object == owner:
                m.object = ghost
        if c.animation_data is not None:
            c.animation_data_clear()  # the ghost's own motion is its parent's
        _paint(c)
        c.select_set(False)
    return ghost


def _copy(ob, collections):
    c = ob.copy()
    if ob.data is not None:
        c.data = ob.data.copy()  # its own display settings and materials
    for coll in collections:
        coll.objects.link(c)
    return c


def _material():
    mat = bpy.data.materials.get(MATERIAL) or bpy.data.materials.new(MATERIAL)
    mat.diffuse_color = COLOR  # the viewport's solid color
    return mat


def _paint(ob):
    ob.color = COLOR
    if ob.type in {"MESH", "CURVE", "SURFACE", "META", "FONT"} and ob.data is not None:
        ob.data.materials.clear()
        ob.data.materials.append(_material())
    else:
        ob.display_type = "WIRE"
        ob.show_wire = True


def _color_bones(ghost):
    if hasattr(ghost.pose, "bone_groups"):  # Blender 3.x: shown in pose mode
        group = ghost.pose.bone_groups.new(name="rotblend original")
        group.color_set = "THEME01"
        for b in ghost.pose.bones:
            b.bone_group = group
        ghost.data.show_group_colors = True
    else:  # 4.0+: bone colors
        for b in ghost.pose.bones:
            b.color.palette = "THEME01"
