"""Earlier bakes: an action rotblend baked into a copy records the action it was made from (its source)
and what it wrote. A bake that meets such a copy bakes its source again and replaces the copy, so that a
second bake is made from the animator's keys, never from the first bake's, and never stacks copies
(`<action>.rotblend.rotblend`). A copy edited since it was baked holds the animator's keys now: it is
never replaced unasked."""
import hashlib

from . import fcurves, read

SOURCE = "rotblend_source"  # on a copy: the action it was baked from (an ID property)
WRITTEN = "rotblend_written"  # on a copy: the fingerprint of its F-curves as the bake left them
SUFFIX = ".rotblend"


def fingerprint(action):
    """A digest of every key of every F-curve of the action, of each property read in bulk (read.BULK):
    frames, values, handles (where a handle type's change moves them), interpolation, easing and key
    type; and the curves' modifiers."""
    h = hashlib.sha1()
    for fc in sorted(fcurves.every_curve(action), key=lambda f: (f.data_path, f.array_index)):
        h.update(f"{fc.data_path}[{fc.array_index}] {fc.mute} {[m.type for m in fc.modifiers]}".encode())
        for name, width, dtype in read.BULK:
            h.update(read.key_array(fc.keyframe_points, name, width, dtype).tobytes())
    return h.hexdigest()


def mark(copy, source):
    """Records on a new copy the action it is baked from."""
    copy[SOURCE] = source


def seal(copy):
    """Records what the bake wrote into the copy (once every plan has written it)."""
    if copy.get(SOURCE) is not None:
        copy[WRITTEN] = fingerprint(copy)


def source_of(action):
    """The action `action` was baked from, where it is a rotblend copy and its source still exists."""
    source = action.get(SOURCE) if hasattr(action, "get") else None
    return source if source is not None and source != action else None


def edited(action):
    """Whether a rotblend copy's keys have changed since its bake wrote them."""
    return action.get(WRITTEN) != fingerprint(action)


def base_name(action):
    """The name of the animator's action a copy's name comes from: one `.rotblend` suffix at most."""
    name = action.name
    while name.endswith(SUFFIX):
        name = name[:-len(SUFFIX)]
    return name


def forget(action):
    """An action no longer a copy of its source (its keys baked in place are the animator's own)."""
    for key in (SOURCE, WRITTEN):
        if key in action:
            del action[key]
