"""The bpy glue: reading rotation F-curves, writing baked keys, the operator, panels and menus."""
