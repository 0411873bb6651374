"""rotblend.hermite_keys (the keys of a bake with a key every step) and rotblend.fit_keys' checks between
samples, through the Python module, against independent oracles: scipy's CubicHermiteSpline through the
keys with the slopes their handles say, numpy's lines, and scipy's rotations."""
import math

import numpy as np
import pytest
import rotblend
from scipy.interpolate import CubicHermiteSpline
from scipy.spatial.transform import Rotation

BOUND = math.radians(0.01)


def fast_curve(t, turns=1.5):
    """A rotation curve over frames t that speeds up and turns its axis: sign-continuous quaternions."""
    s = (t - t[0]) / (t[-1] - t[0])
    rv = np.stack([np.sin(2 * t) * 0.4, np.cos(0.7 * t) * 0.6, turns * np.pi * s * s * (3 - 2 * s)], 1)
    q = Rotation.from_rotvec(rv).as_quat()[:, [3, 0, 1, 2]]
    return q * np.where(np.cumsum(np.r_[0, np.sum(q[1:] * q[:-1], 1) < 0]) % 2, -1, 1)[:, None]


def played(times, values, fit, linear=False):
    """The keys' channels at `times`: per channel a cubic Hermite through the keys (scipy), each key's
    slopes those its handles a third of the way say, or lines (numpy)."""
    at = fit["at"]
    x = times[at]
    out = np.empty((len(times), values.shape[1]))
    for c in range(values.shape[1]):
        y = values[at, c]
        if linear:
            out[:, c] = np.interp(times, x, y)
            continue
        for m in range(len(at) - 1):  # each piece its own spline: the slopes on its two sides may differ
            right = (fit["right"][m, c] - y[m]) / (fit["right_x"][m, c] - x[m])
            left = (y[m + 1] - fit["left"][m + 1, c]) / (x[m + 1] - fit["left_x"][m + 1, c])
            piece = (times >= x[m]) & (times <= x[m + 1])
            out[piece, c] = CubicHermiteSpline(x[m:m + 2], y[m:m + 2], [right, left])(times[piece])
    return out


def angles(a, b):
    ra, rb = (Rotation.from_quat(q[:, [1, 2, 3, 0]] / np.linalg.norm(q, axis=1)[:, None]) for q in (a, b))
    return (ra.inv() * rb).magnitude()


def grid(frames, per_frame=16):
    t = np.arange(frames[0], frames[-1] + 1e-9, 1 / per_frame)
    return t, np.isin(np.round(t * per_frame), np.round(np.asarray(frames) * per_frame))


@pytest.mark.parametrize("turns", [0.5, 1.5, 4.0])
def test_keys_every_frame_play_the_curve_at_every_sixteenth(turns):
    t, keys = grid(np.arange(0.0, 21.0))
    q = fast_curve(t, turns)
    fit = rotblend.hermite_keys(t, q, "QUATERNION", keys, keys & ((t == 0) | (t == 20)), np.zeros(len(t) - 1), BOUND)
    assert set(np.flatnonzero(keys)) <= set(fit["at"])  # every sample stays a key
    got = angles(played(t, q, fit), q)
    assert got.max() <= BOUND and fit["max_angle"] == pytest.approx(got.max(), abs=1e-12)
    assert t[fit["worst"]] == t[np.argmax(got)] or got.max() < 1e-12
    inner = fit["aligned"][1:-1]
    assert inner.all() and not fit["aligned"][0] and not fit["aligned"][-1]  # smooth: one slope at each inner key
    if turns == 4.0:
        assert len(fit["at"]) > keys.sum()  # two turns in 20 frames: keys between some frames
    # a LINEAR key on every frame plays the chord, far off the curve
    chord = angles(played(t, q, {"at": np.flatnonzero(keys)}, linear=True), q)
    assert chord.max() > 10 * BOUND


def test_a_corner_key_has_each_sides_own_slope():
    # Euler X: a parabola, then a line from frame 5 on: the keys on each side of 5 take their own slope
    t, keys = grid([0.0, 2.0, 4.0, 5.0, 7.0, 9.0, 10.0])
    x = np.where(t < 5, 0.02 * t * t, 0.5 + 0.4 * (t - 5))
    values = np.column_stack([x, np.zeros_like(x), np.zeros_like(x)])
    corners = keys & np.isin(t, [0.0, 5.0, 10.0])
    fit = rotblend.hermite_keys(t, values, "XYZ", keys, corners, np.zeros(len(t) - 1), 1e-9)
    m = list(t[fit["at"]]).index(5.0)
    assert (values[fit["at"][m], 0] - fit["left"][m, 0]) / (5.0 - fit["left_x"][m, 0]) == pytest.approx(0.2, abs=1e-9)
    assert (fit["right"][m, 0] - values[fit["at"][m], 0]) / (fit["right_x"][m, 0] - 5.0) == pytest.approx(0.4, abs=1e-9)
    assert not fit["aligned"][m] and fit["max_angle"] < 1e-9
    assert len(fit["at"]) == keys.sum()  # the parabola and the line are cubics: nothing to add


def test_great_arcs_keep_linear_keys_with_more_where_a_step_turns_far():
    # slerp at 29 degrees a frame: Blender's LINEAR quaternion channels play the nlerp, which strays
    # past 0.01 degrees beyond 20 degrees a step: keys between, LINEAR still
    t, keys = grid(np.arange(0.0, 11.0))
    q = Rotation.from_rotvec(np.outer(t * 0.5, [0, 0.6, 0.8])).as_quat()[:, [3, 0, 1, 2]]
    fit = rotblend.hermite_keys(t, q, "QUATERNION", keys, keys, np.ones(len(t) - 1), BOUND)
    assert np.isnan(fit["right_x"]).all() and np.isnan(fit["left_x"]).all()  # no handles: LINEAR keys
    got = angles(played(t, q, fit, linear=True), q)
    assert got.max() <= BOUND and len(fit["at"]) > keys.sum()
    steps = angles(q[fit["at"][:-1]], q[fit["at"][1:]])
    assert steps.max() < math.radians(20.5)


def test_pieces_not_written_get_no_key_and_the_gap_is_kept():
    t, keys = grid(np.arange(0.0, 11.0, 5.0))
    q = fast_curve(t, 6.0)
    pieces = np.where(t[:-1] < 5, 2, 0)  # the first segment is not written (kept, a step)
    fit = rotblend.hermite_keys(t, q, "QUATERNION", keys, keys, pieces, BOUND, min_gap=0.3)
    assert t[fit["at"][1]] == 5.0 and np.isnan(fit["right"][0]).all()
    assert np.diff(t[fit["at"]]).min() >= 0.3 - 1e-12


def test_bad_input_is_refused_naming_it():
    t, keys = grid([0.0, 1.0, 2.0])
    q = fast_curve(t)
    flat = np.zeros(len(t) - 1)
    with pytest.raises(ValueError, match="tolerance"):
        rotblend.hermite_keys(t, q, "QUATERNION", keys, None, flat, 0.0)
    with pytest.raises(ValueError, match="the first and the last point must be keys"):
        rotblend.hermite_keys(t, q, "QUATERNION", np.zeros(len(t), bool), None, flat, BOUND)
    with pytest.raises(ValueError, match=r"pieces\[3\]"):
        rotblend.hermite_keys(t, q, "QUATERNION", keys, None, np.where(np.arange(len(t) - 1) < 3, 0, 1), BOUND)
    with pytest.raises(ValueError, match=r"pieces: expected \(32,\)"):
        rotblend.hermite_keys(t, q, "QUATERNION", keys, None, flat[:-1], BOUND)
    bad = q.copy()
    bad[4, 2] = np.nan
    with pytest.raises(ValueError, match=r"values\[4, 2\]"):
        rotblend.hermite_keys(t, bad, "QUATERNION", keys, None, flat, BOUND)


def test_a_fit_checked_between_its_samples_plays_the_curve_there_too():
    # samples a frame apart and points every 1/16 between: the fit's keys are samples (and, as a bake
    # gives them, the points a key every step needed where a frame turns fast), and its curve is within
    # the tolerance at every point, where a fit of the samples alone swings between them
    t, samples = grid(np.arange(0.0, 41.0))
    q = fast_curve(t, 3.0)
    tolerance = math.radians(0.05)
    every = rotblend.hermite_keys(t, q, "QUATERNION", samples, samples & ((t == 0) | (t == 40)),
                                  np.zeros(len(t) - 1), BOUND)
    may_key = samples.copy()
    may_key[every["at"]] = True
    checked = rotblend.fit_keys(t, q, "QUATERNION", None, tolerance, checks=~may_key)
    assert may_key[checked["at"]].all() and len(checked["at"]) < len(every["at"]) / 2
    got = played_bezier(t, q, checked)
    assert got.max() <= tolerance and checked["max_angle"] <= tolerance
    alone = rotblend.fit_keys(t[samples], q[samples], "QUATERNION", None, tolerance)
    at_samples = {k: v for k, v in alone.items() if k != "at"} | {"at": np.flatnonzero(samples)[alone["at"]]}
    assert played_bezier(t, q, at_samples).max() > 10 * tolerance
    # keys at the samples alone cannot follow a frame that turns this fast: the nearest found, and
    # max_angle says how far it is, as Blender plays it
    coarse = rotblend.fit_keys(t, q, "QUATERNION", None, tolerance, checks=~samples)
    assert coarse["max_angle"] > tolerance
    assert coarse["max_angle"] == pytest.approx(played_bezier(t, q, coarse).max(), rel=1e-3)
    with pytest.raises(ValueError, match="checks"):
        rotblend.fit_keys(t, q, "QUATERNION", None, tolerance, checks=np.ones(len(t), bool))


def played_bezier(t, q, fit):
    """The angle at every point between the curve and Blender's playback of the fitted keys
    (rotblend.evaluate_fcurve, checked against Blender's own in the Blender tests)."""
    at = fit["at"]
    out = np.empty_like(q)
    for c in range(4):
        co = np.column_stack([t[at], q[at, c]])
        left = np.column_stack([np.where(np.isnan(fit["left_x"][:, c]), t[at], fit["left_x"][:, c]),
                                np.where(np.isnan(fit["left"][:, c]), q[at, c], fit["left"][:, c])])
        right = np.column_stack([np.where(np.isnan(fit["right_x"][:, c]), t[at], fit["right_x"][:, c]),
                                 np.where(np.isnan(fit["right"][:, c]), q[at, c], fit["right"][:, c])])
        out[:, c] = rotblend.evaluate_fcurve(co, left, right, np.full(len(at), 2), t)
    return angles(out, q)
