"""The command line's files: every path checked before anything is read or written, and every output
written to a temporary file beside it and renamed, so a failed run leaves no half file and never
touches the input."""
import contextlib
import errno
import os
import shutil
import uuid

INPUTS = (".blend", ".bvh", ".glb", ".gltf")


class PathError(ValueError):
    """A path the command line must not read or write; nothing has been written."""


def _same(a, b):
    return os.path.exists(a) and os.path.exists(b) and os.path.samefile(a, b) or \
        os.path.realpath(a) == os.path.realpath(b)


def check_input(path):
    if not os.path.isfile(path):
        raise PathError(f"{path}: no such file" if not os.path.exists(path) else f"{path}: not a file")
    ext = os.path.splitext(path)[1].lower()
    if ext not in INPUTS:
        raise PathError(f"{path}: unknown input type {ext!r} (expected {', '.join(INPUTS)})")
    if not os.access(path, os.R_OK):
        raise PathError(f"{path}: not readable")


def check_output(option, path, suffix, others):
    """An output path: not a directory, not the input nor another output, in a folder that exists and
    can be written, with the suffix it will hold. others: {option: path} of the paths it must not be."""
    if not path.lower().endswith(suffix):
        raise PathError(f"{option} {path}: must end in {suffix}")
    if os.path.isdir(path):
        raise PathError(f"{option} {path}: is a directory")
    for name, other in others.items():
        if other is not None and _same(path, other):
            raise PathError(f"{option} {path}: is the same file as {name}; rotblend never overwrites it")
    folder = os.path.dirname(os.path.abspath(path))
    if not os.path.isdir(folder):
        raise PathError(f"{option} {path}: no folder {folder}")
    if not os.access(folder, os.W_OK | os.X_OK):
        raise PathError(f"{option} {path}: cannot write into {folder}")
    if os.path.exists(path) and not os.access(path, os.W_OK):
        raise PathError(f"{option} {path}: cannot be replaced (not writable)")


@contextlib.contextmanager
def written_atomically(path):
    """Yields a temporary path beside `path`; renames it onto path when the block succeeds, removes it
    (and Blender's own temporary file for it, `<tmp>@`) when it fails or is interrupted. A disk that
    fills up is said to be full."""
    folder, name = os.path.split(os.path.abspath(path))
    # a name that does not exist yet (not mkstemp's empty file: Blender would keep a .blend1 of it)
    tmp = os.path.join(folder, f".{name}.{uuid.uuid4().hex[:12]}.part{os.path.splitext(name)[1]}")
    try:
        yield tmp
        os.replace(tmp, path)
    except OSError as e:
        if e.errno == errno.ENOSPC:
            raise PathError(f"{path}: the disk holding {folder} is full ({_size(shutil.disk_usage(folder).free)} "
                            "free); nothing written") from None
        raise
    finally:
        for left in (tmp, tmp + "@"):
            if os.path.exists(left):
                os.remove(left)


FULL = 64 << 20  # bytes: a folder with less free than this (or than the input) is on a full disk


def save_failed(path, error, input_path):
    """The PathError for a .blend Blender could not save at path: on a full disk Blender says only
    "No such file or directory" (its temporary file gone), so the free space says which it was."""
    folder = os.path.dirname(os.path.abspath(path))
    free = shutil.disk_usage(folder).free
    said = str(error).strip().removeprefix("Error: ")
    if free < max(FULL, 2 * os.path.getsize(input_path)):
        return PathError(f"{path}: the disk holding {folder} is full ({_size(free)} free; Blender says: {said}); "
                         "nothing written")
    return PathError(f"{path}: Blender could not save it: {said} ({_size(free)} free in {folder}); nothing written")


def _size(n):
    return f"{n / (1 << 20):.1f} MB" if n >= 1 << 20 else f"{n / 1024:.0f} KB"
