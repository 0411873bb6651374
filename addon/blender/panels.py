"""The sidebar panels (3D Viewport and Graph Editor), both drawing the scene's rotblend settings: the
buttons on top, a subpanel per section of options (operators.SECTIONS), and the compare table."""
import bpy

from . import operators, table


class RotblendPanel:
    bl_region_type = "UI"
    bl_category = "rotblend"
    bl_label = "Smooth Rotations"

    def draw(self, context):
        operators.buttons(self.layout, context.scene.rotblend)


class RotblendSection:
    bl_region_type = "UI"
    bl_category = "rotblend"
    bl_options = {"DEFAULT_CLOSED"}
    draw_section = None

    def draw(self, context):
        self.layout.use_property_split = True
        self.layout.use_property_decorate = False
        type(self).draw_section(self.layout, context.scene.rotblend)


class RotblendTable:
    bl_region_type = "UI"
    bl_category = "rotblend"
    bl_label = "Compare"

    @classmethod
    def poll(cls, context):
        return len(context.scene.rotblend.compare_rows) > 0

    def draw(self, context):
        table.draw(self.layout, context.scene.rotblend)


def _classes():
    out = []
    for space, prefix in (("VIEW_3D", "VIEW3D"), ("GRAPH_EDITOR", "GRAPH")):
        parent = type(f"{prefix}_PT_rotblend", (RotblendPanel, bpy.types.Panel), {"bl_space_type": space})
        out.append(parent)
        for name, draw in operators.SECTIONS:
            out.append(type(f"{prefix}_PT_rotblend_{name.lower()}", (RotblendSection, bpy.types.Panel), {
                "bl_space_type": space, "bl_label": name, "bl_parent_id": parent.__name__,
                "draw_section": staticmethod(draw),
                # the path and the keys are what an animator sets first: open
                "bl_options": set() if name in ("Path", "Keys") else {"DEFAULT_CLOSED"}}))
        out.append(type(f"{prefix}_PT_rotblend_compare", (RotblendTable, bpy.types.Panel),
                        {"bl_space_type": space, "bl_parent_id": parent.__name__}))
    return out


CLASSES = _classes()
VIEW3D_PT_rotblend, GRAPH_PT_rotblend = (c for c in CLASSES
                                         if c.__name__ in ("VIEW3D_PT_rotblend", "GRAPH_PT_rotblend"))
