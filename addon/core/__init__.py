"""What rotblend's add-on does that needs no Blender: option names, frames, input checks, reports.
Imported by the bpy glue in ../blender and usable from plain Python."""
