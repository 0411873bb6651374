"""rotblend.fit_keys and rotblend.evaluate_fcurve through the Python module, against independent
oracles: a cubic Bezier solved in double precision with numpy (its x(t) = frame by bisection), and
scipy's rotations (Blender's Euler order XYZ is scipy's extrinsic 'xyz')."""
import math

import numpy as np
import pytest
import rotblend
from scipy.spatial.transform import Rotation


def bezier_at(p0, p1, p2, p3, x):
    """A cubic Bezier segment (points (x, y)) at frames x, in double precision: bisection on x(t)."""
    lo, hi = np.zeros_like(x), np.ones_like(x)

    def cubic(a, b, c, d, t):
        return (1 - t) ** 3 * a + 3 * (1 - t) ** 2 * t * b + 3 * (1 - t) * t * t * c + t ** 3 * d

    for _ in range(60):
        mid = 0.5 * (lo + hi)
        left = cubic(p0[0], p1[0], p2[0], p3[0], mid) < x
        lo, hi = np.where(left, mid, lo), np.where(left, hi, mid)
    return cubic(p0[1], p1[1], p2[1], p3[1], 0.5 * (lo + hi))


def played(times, fit, values, c):
    """Channel c of the fitted keys at `times`, by bezier_at."""
    at, out = fit["at"], np.empty(len(times))
    for m in range(len(at) - 1):
        a, b = at[m], at[m + 1]
        inside = (times >= times[a]) & (times <= times[b])
        out[inside] = bezier_at((times[a], values[a, c]), (fit["right_x"][m, c], fit["right"][m, c]),
                                (fit["left_x"][m + 1, c], fit["left"][m + 1, c]), (times[b], values[b, c]),
                                times[inside])
    return out


def curve(n=241, noise=0.0, seed=0):
    t = np.arange(float(n))
    rng = np.random.default_rng(seed)
    rv = np.stack([np.sin(t / 17) * 1.2, np.cos(t / 23) * 0.8, np.sin(t / 9 + 1) * 0.5], 1)
    rv += rng.normal(0, noise, (n, 3))
    return t, Rotation.from_rotvec(rv)


def quats(r):
    q = r.as_quat()[:, [3, 0, 1, 2]]
    return q * np.where(np.cumsum(np.r_[0, np.sum(q[1:] * q[:-1], 1) < 0]) % 2, -1, 1)[:, None]  # sign-continuous


@pytest.mark.parametrize("mode", ["QUATERNION", "XYZ", "AXIS_ANGLE"])
@pytest.mark.parametrize("tolerance", [0.02, 0.05, 0.5])
def test_the_fitted_keys_play_within_the_tolerance(mode, tolerance):
    t, r = curve()
    if mode == "QUATERNION":
        values = quats(r)
    elif mode == "XYZ":
        values = np.unwrap(r.as_euler("xyz"), axis=0)
    else:
        rv = r.as_rotvec()
        angle = np.linalg.norm(rv, axis=1)
        values = np.column_stack([angle, rv / angle[:, None]])
    fit = rotblend.fit_keys(t, values, mode, None, math.radians(tolerance))
    at = fit["at"]
    assert at[0] == 0 and at[-1] == len(t) - 1 and (np.diff(at) > 0).all()
    assert len(at) < len(t) / 4
    assert fit["left_x"].shape == fit["right_x"].shape == (len(at), values.shape[1])  # each channel's own frames
    got = np.column_stack([played(t, fit, values, c) for c in range(values.shape[1])])
    if mode == "QUATERNION":
        back = Rotation.from_quat(got[:, [1, 2, 3, 0]])
    elif mode == "XYZ":
        back = Rotation.from_euler("xyz", got)
    else:
        back = Rotation.from_rotvec(got[:, 1:] / np.linalg.norm(got[:, 1:], axis=1)[:, None] * got[:, :1])
    worst = np.degrees((back * r.inv()).magnitude()).max()
    # rotblend checks Blender's single-precision playback; in double it is a rounding away
    assert worst <= tolerance * (1 + 1e-3)
    assert math.degrees(fit["max_angle"]) == pytest.approx(worst, abs=1e-4)


def test_fewer_keys_for_a_larger_tolerance_and_every_fixed_sample_a_key():
    t, r = curve(noise=1e-3)
    q = quats(r)
    counts = [len(rotblend.fit_keys(t, q, "QUATERNION", None, math.radians(tol))["at"]) for tol in (0.05, 0.1, 0.3)]
    assert counts[0] > counts[1] > counts[2]
    fixed = np.zeros(len(t), bool)
    fixed[[17, 18, 100, 203]] = True
    fit = rotblend.fit_keys(t, q, "QUATERNION", fixed, math.radians(0.1))
    assert np.isin(np.flatnonzero(fixed), fit["at"]).all()
    assert not fit["aligned"][np.isin(fit["at"], np.flatnonzero(fixed))].any()  # free there: a corner may be


def test_aligned_keys_have_their_handles_on_one_line():
    t, r = curve(n=2001)
    aligned = 0
    for mode, values in (("QUATERNION", quats(r)), ("XYZ", np.unwrap(r.as_euler("xyz"), axis=0))):
        for tolerance in (0.01, 0.02, 0.1):
            fit = rotblend.fit_keys(t, values, mode, None, math.radians(tolerance))
            m = np.flatnonzero(fit["aligned"])
            aligned += len(m)
            x = t[fit["at"][m]]
            left = (values[fit["at"][m]] - fit["left"][m]) / (x[:, None] - fit["left_x"][m])
            right = (fit["right"][m] - values[fit["at"][m]]) / (fit["right_x"][m] - x[:, None])
            np.testing.assert_allclose(left, right, rtol=1e-9, atol=1e-12)
            assert not fit["aligned"][[0, -1]].any()
    assert aligned > 0
    assert not rotblend.fit_keys(t, quats(r), "QUATERNION", None, math.radians(0.01), smooth=False)["aligned"].any()


def test_a_still_curve_needs_its_two_ends():
    t = np.arange(50.0)
    fit = rotblend.fit_keys(t, np.tile([0.3, 0.1, -0.2], (50, 1)), "XYZ", None, math.radians(0.01))
    assert list(fit["at"]) == [0, 49] and fit["max_angle"] < 1e-7  # the values as Blender stores them (float)


def test_bad_input_is_refused_by_name():
    t = np.arange(5.0)
    q = np.tile([1.0, 0, 0, 0], (5, 1))
    with pytest.raises(ValueError, match="tolerance"):
        rotblend.fit_keys(t, q, "QUATERNION", None, 0.0)
    with pytest.raises(ValueError, match="tolerance"):
        rotblend.fit_keys(t, q, "QUATERNION", None, float("nan"))
    with pytest.raises(ValueError, match=r"times\[2\]"):
        rotblend.fit_keys(np.array([0.0, 1, 1, 2, 3]), q, "QUATERNION", None, 0.01)
    with pytest.raises(ValueError, match=r"values\[1, 0\]"):
        rotblend.fit_keys(t, np.where(np.arange(20).reshape(5, 4) == 4, np.nan, q), "QUATERNION", None, 0.01)
    with pytest.raises(ValueError, match="2 samples"):
        rotblend.fit_keys(t[:1], q[:1], "QUATERNION", None, 0.01)
    with pytest.raises(ValueError, match="values: expected shape"):
        rotblend.fit_keys(t, q, "XYZ", None, 0.01)
    with pytest.raises(ValueError, match="fixed"):
        rotblend.fit_keys(t, q, "QUATERNION", np.ones(4, bool), 0.01)
    with pytest.raises(ValueError, match="Euler order"):
        rotblend.fit_keys(t, q, "QUATERNIONS", None, 0.01)


def test_evaluate_fcurve_refuses_what_single_precision_cannot_hold():
    co = np.array([[1.0, 0.0], [5.0, 1.0]])
    with pytest.raises(ValueError, match=r"co\[1, 1\] is not finite and within 1e30"):
        rotblend.evaluate_fcurve([[1.0, 0.0], [5.0, 1e31]], co, co, [2, 2], [2.0])
    with pytest.raises(ValueError, match=r"handle_left\[0, 0\] is not finite"):
        rotblend.evaluate_fcurve(co, [[np.inf, 0.0], [5.0, 1.0]], co, [2, 2], [2.0])
    with pytest.raises(ValueError, match=r"frames\[1\] is not finite and within 1e30"):
        rotblend.evaluate_fcurve(co, co, co, [2, 2], [2.0, 1e31])
    with pytest.raises(ValueError, match="co: an F-curve needs a key"):
        rotblend.evaluate_fcurve(np.zeros((0, 2)), np.zeros((0, 2)), np.zeros((0, 2)), np.zeros(0, int), [2.0])
    # found by the fuzzer: a left handle 1e-30 frames before its key, 1e15 above it, extrapolated
    # linearly: Blender's slope overflows single precision (tests/blender/test_fit.py plays it)
    co, left = np.array([[-5e-30, 768.0], [8.625, 6.25]]), np.array([[-6e-30, 1e15], [6.6875, 6.25]])
    with pytest.raises(ValueError, match=r"frames\[0\]: Blender's evaluation of these keys is not finite there"):
        rotblend.evaluate_fcurve(co, left, co + [[1, 0], [1, 0]], [2, 2], [-1e-4], "LINEAR")


def test_evaluate_fcurve_against_a_double_precision_bezier():
    rng = np.random.default_rng(2)
    for _ in range(50):
        x = np.sort(rng.choice(np.arange(0.0, 60.0, 0.5), 5, replace=False))
        y = rng.normal(0, 2, 5)
        h = np.diff(x)
        # handles within their segments (no correction), anywhere in value
        right = np.stack([x[:-1] + rng.uniform(0.05, 0.95, 4) * h, y[:-1] + rng.normal(0, 2, 4)], 1)
        left = np.stack([x[1:] - rng.uniform(0.05, 0.95, 4) * h, y[1:] + rng.normal(0, 2, 4)], 1)
        co = np.stack([x, y], 1)
        hl, hr = np.vstack([co[:1] - 1, left]), np.vstack([right, co[-1:] + 1])
        frames = rng.uniform(x[0], x[-1], 200)
        ours = rotblend.evaluate_fcurve(co, hl, hr, np.full(5, 2), frames)
        seg = np.clip(np.searchsorted(x, frames) - 1, 0, 3)
        theirs = np.array([bezier_at(co[s], hr[s], hl[s + 1], co[s + 1], np.array([f]))[0]
                           for s, f in zip(seg, frames)])
        np.testing.assert_allclose(ours, theirs, atol=2e-4 * (1 + np.abs(theirs).max()))  # single precision


def test_evaluate_fcurve_constant_linear_and_ends():
    co = np.array([[0.0, 1.0], [10.0, 3.0], [20.0, -1.0]])
    hl = co - [3.0, 0.5]
    hr = co + [3.0, 0.5]
    out = rotblend.evaluate_fcurve(co, hl, hr, [0, 1, 2], [-5.0, 0.0, 5.0, 15.0, 20.0, 25.0])
    np.testing.assert_allclose(out, [1.0, 1.0, 1.0, 1.0, -1.0, -1.0], atol=1e-6)
    out = rotblend.evaluate_fcurve(co, hl, hr, [1, 1, 1], [-5.0, 25.0], "LINEAR")
    np.testing.assert_allclose(out, [0.0, -3.0], atol=1e-6)


def _fit_cases():
    cases = []
    for seed, n, mode in ((1, 241, "QUATERNION"), (2, 30, "XYZ"), (3, 600, "QUATERNION"), (4, 2, "XYZ")):
        t, r = curve(n, noise=0.002, seed=seed)
        values = quats(r) if mode == "QUATERNION" else np.unwrap(r.as_euler("xyz"), axis=0)
        fixed = np.zeros(n, bool)
        fixed[n // 2] = True
        cases.append(dict(times=t, values=values, mode=mode, tolerance=math.radians(0.05), fixed=fixed))
    cases[0]["smooth"] = False
    checks = np.zeros(241, bool)
    checks[1::2] = True  # every other sample only checked
    cases[0].update(fixed=None, checks=checks)
    return cases


def test_fit_keys_many_gives_each_case_fit_keys_result():
    cases = _fit_cases()
    pending = rotblend.fit_keys_many(cases)
    assert len(pending) == len(cases) and 0 <= pending.done <= len(cases)
    got = pending.result()
    assert pending.done == len(cases) and pending.wait(0.0) and pending.result() is got
    ended = pending.ended()
    assert ended.dtype == bool and ended.shape == (len(cases),) and ended.all()
    for case, r in zip(cases, got):  # bit for bit, whichever thread fitted it
        alone = rotblend.fit_keys(**case)
        assert r.keys() == alone.keys()
        assert all(np.array_equal(r[k], alone[k], equal_nan=True) for k in r)
    assert rotblend.fit_keys_many([]).result() == []


def test_fit_keys_many_waits_for_seconds_and_may_be_dropped_unread():
    t, r = curve(20000, noise=0.01)
    case = dict(times=t, values=quats(r), mode="QUATERNION", tolerance=math.radians(0.01))
    pending = rotblend.fit_keys_many([case] * 6)
    steps, seen = 0, 0
    while not pending.wait(0.001):  # the progress between: done never falls, and comes to all
        ended = pending.ended()
        assert seen <= ended.sum() <= pending.done <= 6  # a worker may end one after the wait
        seen = pending.done
        steps += 1
    assert steps > 0 and pending.done == 6  # a wait returns after a fit, and each takes far longer than 1 ms
    assert len(pending.result()) == 6
    for bad in (-1.0, float("nan")):
        with pytest.raises(ValueError, match="seconds: expected a time of 0 or more"):
            pending.wait(bad)
    dropped = rotblend.fit_keys_many([case] * 6)  # still fitting when dropped: the fits begun end, no more
    del dropped


def test_fit_keys_many_checks_every_case_at_once():
    good = _fit_cases()[1]
    t = good["times"]
    with pytest.raises(ValueError, match=r"cases\[1\]: tolerance"):
        rotblend.fit_keys_many([good, dict(good, tolerance=0.0)])
    with pytest.raises(ValueError, match=r"cases\[0\]: times\[2\]"):
        rotblend.fit_keys_many([dict(good, times=np.r_[t[:2], t[1:-1]])])
    with pytest.raises(ValueError, match=r"cases\[0\]: values: expected shape"):
        rotblend.fit_keys_many([dict(good, mode="QUATERNION")])
    with pytest.raises(ValueError, match=r"cases\[0\]: checks: the first and the last"):
        rotblend.fit_keys_many([dict(good, fixed=None, checks=np.ones(len(t), bool))])
    with pytest.raises(ValueError, match=r"cases\[0\]: needs 'tolerance'"):
        rotblend.fit_keys_many([{k: v for k, v in good.items() if k != "tolerance"}])
    with pytest.raises(ValueError, match=r"cases\[0\]: fit_keys has no argument 'tol'"):
        rotblend.fit_keys_many([dict(good, tol=0.1)])
    with pytest.raises(ValueError, match=r"cases\[0\]: mode must be a str"):
        rotblend.fit_keys_many([dict(good, mode=3)])
    with pytest.raises(ValueError, match=r"cases\[1\]: expected a dict"):
        rotblend.fit_keys_many([good, t])
    with pytest.raises(ValueError, match=r"cases: expected a list"):
        rotblend.fit_keys_many(good)
