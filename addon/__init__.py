"""rotblend: bake smooth rotations. Reads rotation F-curves of objects and pose bones, blends the key
rotations as rotations (native C++ module), and rebakes them onto the rig."""

bl_info = {
    "name": "rotblend",
    "author": "rotblend developers",
    "version": (0, 0, 0),  # the build writes the project's version here (CMakeLists.txt)
    "blender": (3, 4, 0),
    "location": "3D Viewport and Graph Editor > Sidebar > rotblend; Object/Pose > Animation",
    "description": "Rebake rotations between keys as real rotations (slerp, spherical Catmull-Rom, C2 B-spline, ...)",
    "category": "Animation",
}

_classes = ()


def register():
    global _classes
    import bpy

    from . import native
    native.load()  # a missing or mismatched module stops the add-on here, with a message saying why
    from .blender import operators, panels, properties, table

    _classes = (properties.RotblendCompareRow, properties.RotblendSettings, operators.ROTBLEND_OT_bake,
                operators.ROTBLEND_OT_compare, *panels.CLASSES)
    for c in _classes:
        bpy.utils.register_class(c)
    bpy.types.Scene.rotblend = bpy.props.PointerProperty(type=properties.RotblendSettings)
    table.register()
    bpy.types.VIEW3D_MT_object_animation.append(operators.menu_entry)
    bpy.types.GRAPH_MT_key.append(operators.menu_entry)


def unregister():
    import bpy

    from .blender import operators, table
    table.unregister()
    bpy.types.GRAPH_MT_key.remove(operators.menu_entry)
    bpy.types.VIEW3D_MT_object_animation.remove(operators.menu_entry)
    del bpy.types.Scene.rotblend
    for c in reversed(_classes):
        bpy.utils.unregister_class(c)
