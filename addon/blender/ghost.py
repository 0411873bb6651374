"""A ghost: a copy of a rig or object that plays the original action, drawn in another color beside
the baked one, so that both can be scrubbed together."""
from . import fcurves

COLOR = (1.0, 0.35, 0.1, 1.0)


def add(owner, original_action):
    ghost = owner.copy()
    if owner.data is not None:
        ghost.data = owner.data.copy()  # its own display settings
    ghost.name = owner.name + ".original"
    for c in owner.users_collection:
        c.objects.link(ghost)
    if ghost.animation_data is None:
        ghost.animation_data_create()
    fcurves.assign(ghost.animation_data, original_action)
    # beside the original: delta transforms add to whatever the action animates
    width = max(max(owner.dimensions), 1.0)
    ghost.delta_location = (owner.delta_location[0] + 1.2 * width, owner.delta_location[1], owner.delta_location[2])
    ghost.color = COLOR
    ghost.show_wire = True
    if ghost.type == "ARMATURE":
        ghost.data.display_type = "STICK"
        _color_bones(ghost)
    else:
        ghost.display_type = "WIRE"
    return ghost


def _color_bones(ghost):
    if hasattr(ghost.pose, "bone_groups"):  # Blender 3.x
        group = ghost.pose.bone_groups.new(name="rotblend original")
        group.color_set = "THEME01"
        for b in ghost.pose.bones:
            b.bone_group = group
        ghost.data.show_group_colors = True
    else:  # 4.0+: bone colors
        for b in ghost.pose.bones:
            b.color.palette = "THEME01"

