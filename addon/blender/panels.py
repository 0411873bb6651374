"""The sidebar panels (3D Viewport and Graph Editor), both drawing the scene's rotblend settings."""
import bpy

from . import operators


class RotblendPanel:
    bl_region_type = "UI"
    bl_category = "rotblend"
    bl_label = "Smooth Rotations"

    def draw(self, context):
        s = context.scene.rotblend
        operators.draw_settings(self.layout, s)
        operators.buttons(self.layout, s)
        operators.draw_compare_table(self.layout, s)


class VIEW3D_PT_rotblend(RotblendPanel, bpy.types.Panel):
    bl_space_type = "VIEW_3D"


class GRAPH_PT_rotblend(RotblendPanel, bpy.types.Panel):
    bl_space_type = "GRAPH_EDITOR"
