"""Opening an input for the command line: .blend, or .bvh / .glb / .gltf through Blender's own
importers, with the two narrow fixes Debian's Blender 3.4.1 needs on Python 3.11 and numpy 1.24."""
import builtins
import contextlib
import os

import bpy


@contextlib.contextmanager
def _bvh_open_without_U():
    """Blender <= 3.4's BVH importer opens files with mode 'rU', which Python 3.11 rejects."""
    from io_anim_bvh import import_bvh

    def open_(file, mode="r", *args, **kwargs):
        return builtins.open(file, mode.replace("U", ""), *args, **kwargs)
    import_bvh.open = open_  # shadows the builtin for that module alone
    try:
        yield
    finally:
        del import_bvh.open


@contextlib.contextmanager
def _numpy_bool():
    """Blender <= 3.4's glTF importer uses np.bool, which numpy 1.24 removed."""
    import numpy as np
    added = "bool" not in np.__dict__
    if added:
        np.bool = bool
    try:
        yield
    finally:
        if added:
            del np.bool


def _enable(module):
    import addon_utils
    addon_utils.enable(module, default_set=True)


def open_input(path, rotate_mode=None):
    """Loads path into Blender."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such file")
    ext = os.path.splitext(path)[1].lower()
    if ext == ".blend":
        bpy.ops.wm.open_mainfile(filepath=path)
        return
    if ext == ".bvh":
        _enable("io_anim_bvh")
        with _bvh_open_without_U():
            kw = {"rotate_mode": rotate_mode} if rotate_mode else {}
            bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True, **kw)
        return
    if ext in (".glb", ".gltf"):
        _enable("io_scene_gltf2")
        with _numpy_bool():
            bpy.ops.import_scene.gltf(filepath=path)
        return
    raise ValueError(f"{path}: unknown input type {ext!r} (expected .blend, .bvh, .glb or .gltf)")


def rekey_rotations(every):
    """Keeps only every `every`-th key of each rotation F-curve in the file (the first and last stay):
    sparse keys, as an animator would set them, from dense motion capture."""
    from . import fcurves
    for action in bpy.data.actions:
        for fc in fcurves.every_curve(action):
            if "rotation" not in fc.data_path:
                continue
            kps = fc.keyframe_points
            n = len(kps)
            for i in reversed(range(1, n - 1)):
                if i % every:
                    kps.remove(kps[i], fast=True)
            fc.update()
