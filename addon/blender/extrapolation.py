"""What an F-curve plays beyond its keys, kept through a bake. With LINEAR extrapolation Blender
extends a curve along its end keys: along the chord to the neighbouring key where the end key is
LINEAR, along its outer handle otherwise (nothing where it is CONSTANT). A rebake gives the end keys
other neighbours and handles, which would turn the motion outside the keys; slopes() reads what the
old curve extends with, and keep() gives the new end keys that slope back without changing what
they play inside:
- a LINEAR first key becomes a BEZIER key whose handles lie on the chord, a third of the way along
  it from either key (such a Bezier plays the chord), with its outer handle along the slope;
- the last key's interpolation plays nothing inside the keys: it becomes BEZIER, its outer handle
  along the slope.
The handles they touch are made FREE where they were placed, so that Blender leaves them there."""

FAR = 1000.0  # frames: the slope is read this far out, where single precision's rounding is a tiny part of it
CLOSE = 1e-6  # a slope this close (per frame, and as much again per unit of slope) is the same
REACH = 1.0  # frames: how far an outer handle reaches out (a short one would round its slope off)


def slopes(fcurve):
    """(before, after): per frame, what a curve with LINEAR extrapolation extends with beyond its first
    and last keys, as Blender evaluates it; None where there is no linear extrapolation of its keys
    alone to keep (CONSTANT, a modifier, no keys)."""
    if fcurve is None or fcurve.extrapolation != "LINEAR" or len(fcurve.modifiers) or not len(fcurve.keyframe_points):
        return None
    kps = fcurve.keyframe_points
    a, b = kps[0].co.x, kps[-1].co.x
    return ((fcurve.evaluate(a) - fcurve.evaluate(a - FAR)) / FAR,
            (fcurve.evaluate(b + FAR) - fcurve.evaluate(b)) / FAR)


def moves(fcurve):
    """Whether the curve moves beyond its keys (linear extrapolation along a slope that is not flat)."""
    ends = slopes(fcurve)
    return ends is not None and any(not _same(e, 0.0) for e in ends)


def _same(now, wanted):
    return abs(now - wanted) <= CLOSE * (1 + abs(wanted))


def _free(*kps_and_sides):
    for kp, side in kps_and_sides:
        setattr(kp, f"handle_{side}_type", "FREE")


def keep(fcurve, wanted):
    """Gives fcurve's end keys the slopes `wanted` (before, after), as slopes() reads them (either None:
    that end is left as it is); returns which ends it changed."""
    kps = fcurve.keyframe_points
    now = slopes(fcurve)
    if now is None or len(kps) < 2:
        return (False, False)
    first = wanted[0] is not None and not _same(now[0], wanted[0]) and kps[0].interpolation != "CONSTANT"
    last = wanted[1] is not None and not _same(now[1], wanted[1])
    if first:
        k0, k1 = kps[0], kps[1]
        _free((k0, "left"), (k0, "right"))
        (x0, y0), (x1, y1) = k0.co, k1.co
        if k0.interpolation == "LINEAR":
            _free((k1, "left"), *([(k1, "right")] if k1.handle_right_type == "ALIGNED" else []))
            k0.interpolation = "BEZIER"
            k0.handle_right = (x0 + (x1 - x0) / 3, y0 + (y1 - y0) / 3)
            k1.handle_left = (x0 + 2 * (x1 - x0) / 3, y0 + 2 * (y1 - y0) / 3)
        k0.handle_left = (x0 - REACH, y0 - wanted[0] * REACH)
    if last:
        k = kps[len(kps) - 1]
        _free((k, "left"), (k, "right"))
        if k.interpolation in ("LINEAR", "CONSTANT"):
            k.interpolation = "BEZIER"
        x, y = k.co
        k.handle_right = (x + REACH, y + wanted[1] * REACH)
    if first or last:
        fcurve.update()
    return (first, last)
