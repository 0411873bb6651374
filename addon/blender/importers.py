"""Opening an input for the command line: .blend, or .bvh / .glb / .gltf through Blender's own
importers, with the two narrow fixes Debian's Blender 3.4.1 needs on Python 3.11 and numpy 1.24."""
import builtins
import contextlib
import os
import re
import sys
import tempfile

import bpy

ROTATION_PATH = re.compile(r"(^|\.)rotation_(euler|quaternion|axis_angle)$")  # not delta_rotation_*
IMPORTERS = {".blend": "Blender's file reader", ".bvh": "the BVH importer", ".glb": "the glTF importer",
             ".gltf": "the glTF importer"}


class ImportFailed(RuntimeError):
    """The input could not be read: one line naming the file and what the importer said."""


@contextlib.contextmanager
def _output_held():
    """Holds what the process writes to stdout and stderr (Blender prints a failing importer's
    traceback there itself); yields a callable returning it. The caller decides whether it is shown."""
    for stream in (sys.stdout, sys.stderr):
        stream.flush()
    saved = [os.dup(1), os.dup(2)]
    with tempfile.TemporaryFile(mode="w+b") as held:
        os.dup2(held.fileno(), 1)
        os.dup2(held.fileno(), 2)
        try:
            yield lambda: (sys.stdout.flush(), sys.stderr.flush(), held.seek(0),
                           held.read().decode("utf-8", "replace"))[-1]
        finally:
            for fd, copy in zip((1, 2), saved):
                os.dup2(copy, fd)
                os.close(copy)


def _last_words(text):
    """The line of an importer's error that says what went wrong: the exception, not the traceback."""
    lines = [s.strip() for s in text.splitlines() if s.strip() and not s.strip().startswith(("Location:", "File \""))]
    return (lines[-1] if lines else "no message").removeprefix("Error: ").removeprefix("Python: ")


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


def _import(path, rotate_mode):
    ext = os.path.splitext(path)[1].lower()
    if ext == ".blend":
        return bpy.ops.wm.open_mainfile(filepath=path)
    if ext == ".bvh":
        _enable("io_anim_bvh")
        with _bvh_open_without_U():
            kw = {"rotate_mode": rotate_mode} if rotate_mode else {}
            return bpy.ops.import_anim.bvh(filepath=path, update_scene_fps=True, update_scene_duration=True, **kw)
    if ext in (".glb", ".gltf"):
        _enable("io_scene_gltf2")
        with _numpy_bool():
            return bpy.ops.import_scene.gltf(filepath=path)
    raise ValueError(f"{path}: unknown input type {ext!r} (expected .blend, .bvh, .glb or .gltf)")


def open_input(path, rotate_mode=None):
    """Loads path into Blender; returns what the importer printed (its log: the command line puts it in
    the report, not on the terminal, where a refusal is one line). Raises ImportFailed, with one line
    and no traceback, where the file cannot be read."""
    if not os.path.isfile(path):
        raise FileNotFoundError(f"{path}: no such file")
    who = IMPORTERS.get(os.path.splitext(path)[1].lower(), "the importer")
    with _output_held() as held:
        try:
            result = _import(path, rotate_mode)
            error = None if "FINISHED" in result else f"{who} gave up ({', '.join(sorted(result))})"
        except RuntimeError as e:
            error = _last_words(str(e))
        said = held()
    if error is not None:
        says = _last_words(said) if "gave up" in error and said.strip() else error
        raise ImportFailed(f"{path}: cannot be read: {who} says: {says}")
    return said


def newer_file(path):
    """Where the .blend just opened was saved by a newer Blender than this one, the Blender it names
    ("4.3"), else None: writing it back would lose what this Blender cannot read."""
    if not path.lower().endswith(".blend"):
        return None
    saved, ours = tuple(bpy.data.version), tuple(getattr(bpy.app, "version_file", bpy.app.version))
    return f"{saved[0]}.{saved[1]}" if saved > ours else None


def save_copy(path):
    """Saves what is open as a copy at path. Raises RuntimeError with what Blender said, which is not
    printed (the command line says it in its own one line)."""
    with _output_held():
        try:
            bpy.ops.wm.save_as_mainfile(filepath=path, check_existing=False, copy=True)
            return
        except RuntimeError as e:
            error = _last_words(str(e))
    raise RuntimeError(error)


def rekey_rotations(every):
    """Keeps only every `every`-th key of each rotation F-curve in the file (the first and last stay):
    sparse keys, as an animator would set them, from dense motion capture."""
    from . import fcurves
    for action in bpy.data.actions:
        for fc in fcurves.every_curve(action):
            if not ROTATION_PATH.search(fc.data_path):
                continue
            kps = fc.keyframe_points
            n = len(kps)
            for i in reversed(range(1, n - 1)):
                if i % every:
                    kps.remove(kps[i], fast=True)
            fc.update()
