"""What a plan writes (output_of): the rebaked rotations as the channels of the rotation mode written,
per segment how they are written, and which channels; and into which action each plan writes
(output_actions): a copy per group of owners of an action whose bakes agree, or the action itself in
place. Every refusal here comes before anything is written."""
from dataclasses import dataclass

import bpy
import numpy as np

from ..core import segments
from ..core.checks import Refusal
from . import earlier, fcurves, read, switch
from .plan import segment_modes
from .targets import CHANNELS, EULER_MODES


@dataclass
class Output:
    """What a plan writes: the channels of `prop` in rotation mode `mode`, at the plan's samples."""
    prop: str
    mode: str
    values: np.ndarray  # (S, channels)
    continued: np.ndarray  # (S, channels): where values jump to another branch, the sample continued (to_channels)
    signs: np.ndarray  # (K,) -1 where a quaternion key's sign is flipped to continue the samples before it
    modes: np.ndarray  # (K-1,) per segment how it is written: segments.KEEP, STEP, STEPS or SAMPLES
    channels: list  # the channels written (none where Blender already plays every segment right)
    new: list  # of them, those the action did not animate before (the rebake turns them)



MOVES = 1e-7  # radians (or quaternion units): an unkeyed channel the rebake moves more than this is written


def output_of(native, plan, quats, options):
    """The Output of a plan rebaked to quats; raises Refusal (nothing written yet) where writing it
    would change what the bake was not asked to: a muted channel, or one an NLA strip beneath plays."""
    mode = "QUATERNION" if options.output_mode == "QUATERNION" else plan.target.rotation_mode
    prop = CHANNELS[mode][0]
    same = prop == plan.prop
    where = f"{plan.target.name}: {plan.target.data_path(plan.prop)}"
    if not same and plan.beneath:
        c, tracks = next(iter(plan.beneath.items()))
        raise Refusal(f"{where}[{c}] is also played by NLA track '{tracks[0]}' beneath the action, which a switch "
                      "to quaternion rotation would silence; keep the rotation mode (output mode KEEP)")
    if not same:
        switch.refuse_animated_delta(plan.target, plan.anim_data)
    key_at = np.searchsorted(plan.samples, plan.key_frames)
    if same:  # the keys as keyed (720 degrees stays 720), the rebake between them continuing from each
        values, signs, continued = native.to_channels(quats, mode, compatible=plan.sample_values[0], key_at=key_at,
                                                      key_values=plan.key_values,
                                                      reference=plan.sample_values if mode in EULER_MODES else None)
    else:
        values, _, continued = native.to_channels(quats, mode)
        signs = np.ones(len(plan.key_frames))
    if same and mode == "QUATERNION" and plan.as_blender.any():
        # where the rebake is Blender's own playback, its channels as they are (Blender interpolates
        # them, not the unit quaternions of their rotations), with the sign the samples continue on
        seg = np.clip(segments.segment_of(plan.key_frames, plan.samples), 0, len(plan.key_frames) - 2)
        own = plan.as_blender[seg]
        if own.any():
            raw = plan.sample_values[own]
            sign = np.where(np.einsum("ij,ij->i", raw, values[own]) < 0, -1.0, 1.0)
            values[own] = continued[own] = raw * sign[:, None]
    if np.array_equal(continued, values):  # no jump to another branch: one array, held until it is written
        continued = values
    modes = segment_modes(plan, same, options)
    a, b = plan.span
    still = plan.kinds[a:b] == segments.STILL
    if options.tolerance > 0:  # the fit thins the keys of sampled holds to one: those are written
        still &= ~segments.sampled_segments(plan.key_frames[a:b + 1], options.step)
    untouched = (modes[a:b] == segments.KEEP) | still
    if same and untouched.all() and (signs[a:b + 1] > 0).all() and not options.bake_modifiers:
        # Blender already plays it right (its segments kept, or holding still): nothing changes
        return Output(prop, mode, values, continued, signs, modes, [], [])
    if not same:
        return Output(prop, mode, values, continued, signs, modes, list(range(values.shape[1])), [])
    span = (plan.samples >= plan.key_frames[a]) & (plan.samples <= plan.key_frames[b])
    if options.bake_modifiers and (a, b) != (0, len(plan.key_frames) - 1):
        for c, fc in enumerate(plan.curves):
            others = [m.type for m in read.baked_modifiers(fc)]
            if others:
                raise Refusal(f"{where}[{c}]'s {', '.join(others)} modifier plays outside the frame range too, where "
                              "baking it away would change the curve; bake the whole range, or turn off Bake Modifiers")
    channels, new = [], []
    for c, fc in enumerate(plan.curves):
        if fc is not None:
            channels.append(c)
            continue
        if not (np.abs(values[span, c] - plan.sample_values[span, c]) > MOVES).any():
            continue  # unkeyed (or muted) and the rebake leaves it where it is: not written
        if plan.muted[c]:
            raise Refusal(f"{where}[{c}] is muted, and the rebake of the other channels turns it: unmute it to "
                          "bake it with them, or delete it to bake without it")
        if c in plan.beneath:
            raise Refusal(f"{where}[{c}] is not keyed in action '{plan.action.name}' but played by NLA track "
                          f"'{plan.beneath[c][0]}' beneath; the rebake turns it, and a key there would mask the track")
        channels.append(c)
        new.append(c)
    return Output(prop, mode, values, continued, signs, modes, channels, new)


def _signature(outputs):
    """What an owner's bake of one action writes, to tell which owners can share one copy."""
    return tuple(sorted((p.target.bone.name if p.target.bone else "", o.prop, o.mode, tuple(o.channels),
                         p.key_frames.tobytes(), p.samples.tobytes(), o.values.tobytes(), o.signs.tobytes())
                        for p, o in outputs))


def owner_groups(plans, outputs):
    """[(action, {owner: [plan index]}, [[owner] per group])] per action the plans bake (those with an
    Output): owners of one action whose bakes come out the same form one group; an owner alone is its
    own group, nothing to tell apart."""
    by_action = {}
    for n, (p, o) in enumerate(zip(plans, outputs)):
        if o is not None:
            by_action.setdefault(p.action.name_full, {}).setdefault(p.anim_data.id_data.name, []).append(n)
    out = []
    for owners in by_action.values():
        groups = {}
        for owner, idx in owners.items():
            key = _signature([(plans[n], outputs[n]) for n in idx]) if len(owners) > 1 else None
            groups.setdefault(key, []).append(owner)
        out.append((plans[next(iter(owners.values()))[0]].action, owners, list(groups.values())))
    return out


def in_place_refusals(plans, outputs, in_place):
    """{plan index: Refusal} where a bake in place would put bakes that differ into one action: an
    action can only hold one bake, so every owner of it is refused (output_actions)."""
    if not in_place:
        return {}
    out = {}
    for action, owners, groups in owner_groups(plans, outputs):
        if len(groups) > 1:
            e = Refusal(f"action '{action.name}' is shared by {', '.join(sorted(owners))}, whose bakes differ (their "
                        "rotation modes or rest values do): one action cannot hold them all in place; bake into new "
                        "actions instead")
            out.update({n: e for idx in owners.values() for n in idx})
    return out


def writers(plans, groups):
    """Per plan whether it writes its action (output_actions), from owner_groups' `groups`: those of the
    first owner of each group of owners of an action; the others share what it writes. Nothing is
    changed here."""
    writes = [False] * len(plans)
    for _, owners, members_of in groups:
        for members in members_of:
            for n in owners[members[0]]:
                writes[n] = True
    return writes


def output_actions(plans, groups, in_place, report):
    """Per plan, the action it is written into (writers says which plan writes it; the others share the
    result), from owner_groups' `groups`. Each group of owners of one action gets a copy:
    `<action>.rotblend`, or where they differ (other rotation modes, other rest values)
    `<action>.rotblend.<owner>`. The original keeps a fake user. In place, the
    action itself (in_place_refusals has left one group to each). Lists the copies in
    report['actions']['copies']."""
    into = [None] * len(plans)
    copies = report["actions"].setdefault("copies", [])
    for action, owners, members_of in groups:
        for members in members_of:
            replaced = {plans[n].replaces.name_full: plans[n].replaces for owner in members for n in owners[owner]
                        if plans[n].replaces is not None}
            if in_place and not replaced:
                out = action
            else:
                out = action.copy()
                owner = f".{members[0]}" if len(members_of) > 1 else ""
                out.name = earlier.base_name(action) + earlier.SUFFIX + owner
                earlier.mark(out, action)
                action.use_fake_user = True
                copies.append({"action": out.name, "original": action.name, "owners": members})
            if in_place:  # a copy edited since its bake, baked in place: the animator's own action now
                earlier.forget(action)
            for owner in members:
                for n in owners[owner]:
                    into[n] = out
                p = plans[owners[owner][0]]
                _use(p.anim_data, p.replaces or action, out)
            for old in replaced.values():  # the earlier copy, replaced where nothing else plays it
                name = old.name
                if old.users == 0:
                    bpy.data.actions.remove(old)
                    out.name = name
                    copies[-1]["replaces"] = name
                else:
                    copies[-1]["beside"] = name
    return into


def _use(anim_data, action, out):
    """Make anim_data play `out` wherever it played `action`: as its active action, in its NLA strips."""
    if out == action:
        return
    if anim_data.action == action:
        fcurves.assign(anim_data, out)
    for _, strip in read.strips(anim_data, every=True):
        if strip.action == action:
            frames = (strip.frame_start, strip.frame_end, strip.action_frame_start, strip.action_frame_end)
            fcurves.assign(strip, out)
            strip.frame_start, strip.frame_end, strip.action_frame_start, strip.action_frame_end = frames
