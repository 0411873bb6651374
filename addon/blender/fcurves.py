"""The one place that knows where an action keeps its F-curves: action.fcurves up to Blender 4.4,
and the slotted actions' channelbags from 4.4 on (5.0 removed action.fcurves).

`user` is what plays the action, and so names its slot in 4.4+: the AnimData whose active action it
is, or the NLA strip that plays it (both have action_slot)."""


def _channelbag(action, user, ensure=False):
    slot = getattr(user, "action_slot", None) if user is not None else None
    if slot is not None and slot.id_data != action:  # the user plays a copy of it: the slot of the same name
        slot = next((s for s in action.slots if s.identifier == slot.identifier), None)
    if slot is None:
        if not ensure or not action.slots:
            return None
        slot = action.slots[0]
    if not action.layers:
        if not ensure:
            return None
        action.layers.new("Layer")
    layer = action.layers[0]
    if not layer.strips:
        if not ensure:
            return None
        layer.strips.new(type='KEYFRAME')
    strip = layer.strips[0]
    return strip.channelbag(slot, ensure=True) if ensure else strip.channelbag(slot)


def is_layered(action):
    return getattr(action, "is_action_layered", False) or not hasattr(action, "fcurves")


def every_curve(action):
    """Every F-curve of the action, of every slot."""
    if is_layered(action):
        return [fc for layer in action.layers for strip in layer.strips for bag in strip.channelbags
                for fc in bag.fcurves]
    return list(action.fcurves)


def find(action, user, data_path, index):
    if is_layered(action):
        bag = _channelbag(action, user)
        return bag.fcurves.find(data_path, index=index) if bag else None
    return action.fcurves.find(data_path, index=index)


def new(action, user, data_path, index, group):
    if not is_layered(action):
        return action.fcurves.new(data_path, index=index, action_group=group)
    bag = _channelbag(action, user, ensure=True)
    if "group_name" in bag.fcurves.bl_rna.functions["new"].parameters:  # 5.0+
        return bag.fcurves.new(data_path, index=index, group_name=group)
    fc = bag.fcurves.new(data_path, index=index)  # 4.4 and 4.5: the group is set after
    if group:
        fc.group = bag.groups.get(group) or bag.groups.new(group)
    return fc


def remove(action, user, fcurve):
    if is_layered(action):
        _channelbag(action, user).fcurves.remove(fcurve)
    else:
        action.fcurves.remove(fcurve)


def assign(user, action):
    """Make `user` (an AnimData: its active action; an NLA strip: the action it plays) play action,
    keeping the slot in 4.4+ (the one of the same identifier)."""
    slot = getattr(user, "action_slot", None)
    user.action = action
    if slot is not None and hasattr(action, "slots"):
        for s in action.slots:
            if s.identifier == slot.identifier:
                user.action_slot = s
                break
