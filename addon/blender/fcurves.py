"""The one place that knows where an action keeps its F-curves: action.fcurves up to Blender 4.4,
and the slotted actions' channelbags from 4.4 on (5.0 removed action.fcurves)."""


def _channelbag(action, anim_data, ensure=False):
    slot = anim_data.action_slot if anim_data is not None else None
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


def find(action, anim_data, data_path, index):
    if is_layered(action):
        bag = _channelbag(action, anim_data)
        return bag.fcurves.find(data_path, index=index) if bag else None
    return action.fcurves.find(data_path, index=index)


def new(action, anim_data, data_path, index, group):
    if is_layered(action):
        return _channelbag(action, anim_data, ensure=True).fcurves.new(data_path, index=index, group_name=group)
    return action.fcurves.new(data_path, index=index, action_group=group)


def remove(action, anim_data, fcurve):
    if is_layered(action):
        _channelbag(action, anim_data).fcurves.remove(fcurve)
    else:
        action.fcurves.remove(fcurve)


def assign(anim_data, action):
    """Make action the active one, keeping the slot in 4.4+."""
    slot = getattr(anim_data, "action_slot", None)
    anim_data.action = action
    if slot is not None and hasattr(action, "slots"):
        for s in action.slots:
            if s.identifier == slot.identifier:
                anim_data.action_slot = s
                break
