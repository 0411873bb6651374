"""The tests' one door to F-curves, in every Blender's API: `action.fcurves` up to 4.3, the slotted
actions' channelbags from 4.4 on (5.0 removed `action.fcurves`). As addon/blender/fcurves.py is for the
add-on; the tests keep their own, so that they do not lean on the code they test."""


def layered(action):
    return not hasattr(action, "fcurves")


def _bags(action):
    return [bag for layer in action.layers for strip in layer.strips for bag in strip.channelbags]


def _bag(action, ensure=False, id_type="OBJECT"):
    """The channelbag of the action's first slot (made, with a layer and a strip, where ensure)."""
    if not action.slots:
        if not ensure:
            return None
        action.slots.new(id_type=id_type, name=action.name)
    if not action.layers:
        if not ensure:
            return None
        action.layers.new("Layer")
    layer = action.layers[0]
    if not layer.strips:
        if not ensure:
            return None
        layer.strips.new(type="KEYFRAME")
    return layer.strips[0].channelbag(action.slots[0], ensure=ensure)


class Curves:
    """An action's F-curves, as `action.fcurves` was: iterate, index, find, new, remove."""

    def __init__(self, action):
        self.action = action

    def _all(self):
        return list(self.action.fcurves) if not layered(self.action) else \
            [fc for bag in _bags(self.action) for fc in bag.fcurves]

    def __iter__(self):
        return iter(self._all())

    def __len__(self):
        return len(self._all())

    def __getitem__(self, i):
        return self._all()[i]

    def find(self, data_path, index=0):
        if not layered(self.action):
            return self.action.fcurves.find(data_path, index=index)
        for bag in _bags(self.action):
            fc = bag.fcurves.find(data_path, index=index)
            if fc is not None:
                return fc
        return None

    def new(self, data_path, index=0, action_group=""):
        if not layered(self.action):
            return self.action.fcurves.new(data_path, index=index, action_group=action_group)
        return _bag(self.action, ensure=True).fcurves.new(data_path, index=index, group_name=action_group)

    def remove(self, fcurve):
        if not layered(self.action):
            return self.action.fcurves.remove(fcurve)
        for bag in _bags(self.action):
            if any(fc == fcurve for fc in bag.fcurves):
                return bag.fcurves.remove(fcurve)
        raise ValueError(f"{fcurve.data_path}[{fcurve.array_index}] is not in {self.action.name}")


def of(x):
    """The F-curves of an action, or of an object's (or an ID's) active action."""
    action = x.animation_data.action if hasattr(x, "animation_data") else x
    return Curves(action)


def rotation_key_frames(x):
    """{rotation property's data path: the frames any of its channels is keyed at}, for an action or an
    owner's active action: a rotation keyed at one frame counts once, however many channels it keys."""
    import numpy as np
    frames = {}
    for fc in of(x):
        if "rotation" in fc.data_path:
            co = np.empty(2 * len(fc.keyframe_points), np.float32)
            fc.keyframe_points.foreach_get("co", co)
            frames.setdefault(fc.data_path, []).append(co[0::2])
    return {path: np.unique(np.concatenate(f)) for path, f in frames.items()}


def new_action(name):
    """An empty action that takes F-curves in every Blender (in 4.4+ with a slot for objects)."""
    import bpy
    action = bpy.data.actions.new(name)
    if layered(action) or hasattr(action, "slots"):
        _bag(action, ensure=True)
    return action


def assign(owner, action):
    """owner plays action as its active action; in 4.4+ through the action's first slot where Blender
    picks none itself (it does only for a slot named after the owner), as an animator sharing an action
    between objects picks it."""
    ad = owner.animation_data or owner.animation_data_create()
    ad.action = action
    if getattr(ad, "action_slot", "none") is None and action.slots:
        ad.action_slot = action.slots[0]


def select_bone(armature, name, state=True):
    """Selects a bone for pose mode: Bone.select up to 4.x, PoseBone.select from 5.0."""
    bone = armature.data.bones[name]
    (bone if hasattr(bone, "select") else armature.pose.bones[name]).select = state
