"""rotblend.resample and resample_many against the independent reference (reference.py) and scipy."""
import threading

import numpy as np
import pytest
from hypothesis import example, given, settings, strategies as st
from scipy.spatial.transform import Rotation, RotationSpline, Slerp

import reference
import rotblend
from reference import angle_between, as_rotation, to_wxyz

PAIRS = [(m, s) for m in rotblend.METHODS for s in rotblend.SCHEMES if s not in ("squad", "c2") or m == "geodesic"]


def keys(seed, K=8, step=1.2, uneven=True):
    rng = np.random.default_rng(seed)
    times = np.cumsum(np.r_[1.0, rng.uniform(0.4, 3.0, K - 1) if uneven else np.ones(K - 1)])
    rv = np.cumsum(rng.normal(size=(K, 3)) * step / np.sqrt(3), axis=0)
    q = to_wxyz(Rotation.from_rotvec(rv))
    q[1::3] *= -2.5  # any sign, any norm
    return times, q


def test_names():
    assert rotblend.METHODS == ("quaternion", "expmap", "euler", "matrix", "geodesic")
    assert rotblend.SCHEMES == ("linear", "catmull_rom", "bspline", "squad", "c2")
    assert rotblend.KNOTS == ("uniform", "time")
    assert rotblend.ORDERS == ("XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX")


@pytest.mark.parametrize("knots", rotblend.KNOTS)
@pytest.mark.parametrize("method,scheme", PAIRS)
def test_every_pair_matches_the_reference(method, scheme, knots):
    times, q = keys(10, K=7, step=0.8)  # steps small enough that Euler angles unwrap unambiguously
    samples = np.linspace(times[0] - 1, times[-1] + 1, 301)
    got = rotblend.resample(times, q, samples, method=method, scheme=scheme, knots=knots, order="YZX")
    want = reference.resample(times, q, samples, method, scheme, knots, order="YZX")
    assert got.shape == (301, 4) and got.dtype == np.float64
    assert np.allclose(np.linalg.norm(got, axis=1), 1, atol=1e-14)
    assert (np.sum(got[1:] * got[:-1], axis=1) >= 0).all()  # sign-continuous
    assert angle_between(got, want).max() < 1e-9


def test_geodesic_linear_is_scipy_slerp():
    times, q = keys(11, K=20, step=2.0)
    samples = np.linspace(times[0], times[-1], 2000)
    got = rotblend.resample(times, q, samples, method="geodesic", scheme="linear")
    assert angle_between(got, to_wxyz(Slerp(times, as_rotation(q))(samples))).max() < 1e-12


def test_geodesic_catmull_rom_is_close_to_scipy_rotation_spline():
    # Both are C1 interpolating cubics through the same keys, built differently: they agree at the keys
    # and stay near each other between them.
    times, q = keys(12, K=20, step=0.3, uneven=False)
    samples = np.linspace(times[0], times[-1], 2000)
    got = rotblend.resample(times, q, samples)
    spline = to_wxyz(RotationSpline(times, as_rotation(q))(samples))
    assert np.degrees(angle_between(got, spline).max()) < 2.0
    at_keys = rotblend.resample(times, q, times)
    assert angle_between(at_keys, q).max() < 1e-12


@pytest.mark.parametrize("knots", rotblend.KNOTS)
@pytest.mark.parametrize("method,scheme", [p for p in PAIRS if p[1] != "bspline"])
def test_interpolating_schemes_hit_every_key(method, scheme, knots):
    times, q = keys(13, K=10, step=2.0)
    got = rotblend.resample(times, q, times, method=method, scheme=scheme, knots=knots)
    unit = q / np.linalg.norm(q, axis=1)[:, None]
    assert np.abs(np.abs(np.sum(got * unit, axis=1)) - 1).max() < 1e-12
    assert (np.abs(got - unit * np.sign(np.sum(got * unit, axis=1))[:, None]).max()) < 1e-12
    # as a bake asks (each segment's kind and timing given): at its keys a curve is the key itself, bit
    # for bit what a held key gives
    def at_keys(kind):
        return rotblend.resample(times, q, times, method=method, scheme=scheme, knots=knots, kinds=[kind] * 9,
                                 progress=np.full(10, np.nan))
    assert (at_keys("curve") == at_keys("constant")).all()


def test_time_knots_remove_speed_jumps_at_uneven_keys():
    # Keys 45 degrees apart about one axis at uneven times: constant angular rate is the right answer.
    times = np.array([0.0, 1.0, 5.0, 6.0, 10.0])
    q = to_wxyz(Rotation.from_rotvec(np.outer(times * np.radians(9), [0, 0, 1])))
    s = np.linspace(0, 10, 1001)
    speed = {}
    for knots in rotblend.KNOTS:
        r = rotblend.resample(times, q, s, knots=knots)
        step = angle_between(r[1:], r[:-1])
        speed[knots] = step.max() / step.min()
    assert speed["time"] < 1 + 1e-6
    assert speed["uniform"] > 1.5


def test_one_key_and_antipodal_keys():
    one = rotblend.resample([3.0], [[0, 0, 2, 0]], [0, 3, 10])
    assert np.allclose(one, [[0, 0, 1, 0]] * 3)
    # keys exactly 180 degrees apart: defined, finite, and the turn is 180 degrees as documented
    for method, scheme in PAIRS:
        r = rotblend.resample([0, 1, 2], [[1, 0, 0, 0], [0, 0, 0, 1], [1, 0, 0, 0]], np.linspace(0, 2, 21),
                              method=method, scheme=scheme)
        assert np.isfinite(r).all(), (method, scheme)
        assert np.allclose(np.linalg.norm(r, axis=1), 1)


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 10_000), st.sampled_from(PAIRS), st.sampled_from(rotblend.KNOTS))
def test_outputs_are_rotations_and_geodesic_is_left_invariant(seed, pair, knots):
    method, scheme = pair
    times, q = keys(seed, K=6, step=2.5)
    s = np.linspace(times[0] - 0.5, times[-1] + 0.5, 97)
    r = rotblend.resample(times, q, s, method=method, scheme=scheme, knots=knots)
    m = as_rotation(r).as_matrix()
    assert np.abs(np.einsum("nij,nkj->nik", m, m) - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(m) - 1).max() < 1e-12
    # shifting time changes nothing
    shifted = rotblend.resample(times + 100.0, q, s + 100.0, method=method, scheme=scheme, knots=knots)
    assert angle_between(r, shifted).max() < 1e-9
    if method in ("geodesic", "quaternion", "matrix"):  # blends that commute with a rotation of the rig
        g = Rotation.from_rotvec(np.random.default_rng(seed).normal(size=3))
        moved = rotblend.resample(times, to_wxyz(g * as_rotation(q)), s, method=method, scheme=scheme, knots=knots)
        assert angle_between(moved, to_wxyz(g * as_rotation(r))).max() < 1e-9


def test_resample_many_matches_resample_per_track():
    tracks = [keys(20 + n, K=1 + n % 5) for n in range(9)]
    samples = [np.linspace(-1, t[-1] + 1, 50 + n) for n, (t, _) in enumerate(tracks)]
    orders = [rotblend.ORDERS[n % 6] for n in range(9)]
    ko = np.cumsum([0] + [len(t) for t, _ in tracks])
    so = np.cumsum([0] + [len(s) for s in samples])
    for threads in (0, 1, 3):
        out = rotblend.resample_many(ko, np.concatenate([t for t, _ in tracks]), np.vstack([q for _, q in tracks]),
                                     so, np.concatenate(samples), method="euler", scheme="bspline", order=orders,
                                     threads=threads)
        for n, (t, q) in enumerate(tracks):
            one = rotblend.resample(t, q, samples[n], method="euler", scheme="bspline", order=orders[n])
            assert np.array_equal(out[so[n]: so[n + 1]], one)


def test_resample_many_releases_the_gil():
    times, q = keys(30, K=1000)
    samples = np.linspace(0, times[-1], 3_000_000)
    ticks = []
    done = threading.Event()

    def tick():
        while not done.is_set():
            ticks.append(1)
    t = threading.Thread(target=tick)
    t.start()
    try:
        rotblend.resample_many([0, 1000], times, q, [0, len(samples)], samples, threads=1)
    finally:
        done.set()
        t.join()
    # with the GIL held during the call, the ticking thread would get at most a switch interval or two
    assert len(ticks) > 10_000


BAD = [
    (dict(key_times=np.zeros((2, 2))), r"key_times: expected shape \(N,\), got \(2, 2\)"),
    (dict(key_quats=np.ones((3, 3))), r"key_quats: expected shape \(N, 4\), got \(3, 3\)"),
    (dict(key_quats=np.ones((2, 4))), "key_quats: 2 quaternions for 3 key_times"),
    (dict(key_times=np.array(["a", "b", "c"])), "key_times: expected real numbers"),
    (dict(key_times=[], key_quats=np.zeros((0, 4))), r"no keys \(K = 0\)"),
    (dict(key_times=[0, 1, np.inf]), r"key_times\[2\] is not finite"),
    (dict(key_times=[0, 2, 2]), r"key_times\[2\] = 2 is not greater than key_times\[1\] = 2"),
    (dict(key_quats=[[1, 0, 0, 0], [0, 0, 0, 0], [1, 0, 0, 0]]), r"key_quats\[1\] is a zero quaternion"),
    (dict(key_quats=[[1, 0, 0, 0], [1, 0, 0, 0], [np.nan, 0, 0, 0]]), r"key_quats\[2\] has a non-finite"),
    (dict(sample_times=[0, np.nan]), r"sample_times\[1\] is not finite"),
    (dict(sample_times=[0, 1, -np.inf]), r"sample_times\[2\] is not finite"),
    (dict(sample_times=[np.inf] + [0.5] * 20), r"sample_times\[0\] is not finite"),
    (dict(method="slerp"), "method: unknown method 'slerp' \\(expected one of quaternion, expmap"),
    (dict(scheme="hermite"), "scheme: unknown scheme 'hermite'"),
    (dict(knots="chordal"), "knots: unknown knots 'chordal'"),
    (dict(order="XYX", method="euler"), "order: unknown Euler order 'XYX'"),
    (dict(method="matrix", scheme="squad"), "'squad' works only with method 'geodesic'"),
]


@pytest.mark.parametrize("change,message", BAD)
def test_bad_input_is_a_clear_value_error(change, message):
    args = dict(key_times=[0.0, 1.0, 2.0], key_quats=np.tile([1.0, 0, 0, 0], (3, 1)), sample_times=[0.5])
    args.update(change)
    with pytest.raises(ValueError, match=message):
        rotblend.resample(**args)


def test_bad_batches_name_the_track():
    q = np.tile([1.0, 0, 0, 0], (4, 1))
    with pytest.raises(ValueError, match=r"track 1: key_times\[3\]"):
        rotblend.resample_many([0, 2, 4], [0, 1, 5, 5], q, [0, 1, 2], [0.0, 1.0])
    with pytest.raises(ValueError, match="key_offsets"):
        rotblend.resample_many([0, 3, 2], [0, 1, 2, 3], q, [0, 1, 2], [0.0, 1.0])
    with pytest.raises(ValueError, match="the last offset is 3, expected 4"):
        rotblend.resample_many([0, 3], [0, 1, 2, 3], q, [0, 2], [0.0, 1.0])
    with pytest.raises(ValueError, match="order: 1 orders for 2 tracks"):
        rotblend.resample_many([0, 2, 4], [0, 1, 0, 1], q, [0, 1, 2], [0.0, 1.0], order=["XYZ"])


@pytest.mark.parametrize("method,scheme", PAIRS)
@pytest.mark.parametrize("seed", [40, 41, 42])
def test_no_jumps_even_with_uneven_large_angle_keys(method, scheme, seed):
    # Keys up to 170 degrees apart, gaps from 1 to 50 frames: the curve may be fast, never discontinuous.
    # A jump keeps its size however finely it is sampled; motion shrinks with the step.
    rng = np.random.default_rng(seed)
    times = np.cumsum(np.r_[1.0, rng.choice([1.0, 4.0, 50.0], 7)])
    q = to_wxyz(Rotation.from_rotvec(np.cumsum(rng.normal(size=(8, 3)) * np.radians(170) / np.sqrt(3), axis=0)))
    for knots in rotblend.KNOTS:
        steps = []
        for n in (20_000, 200_000):
            r = rotblend.resample(times, q, np.linspace(times[0], times[-1], n), method=method, scheme=scheme,
                                  knots=knots)
            steps.append(angle_between(r[1:], r[:-1]).max())
        assert steps[1] < 0.3 * steps[0], (knots, np.degrees(steps))


def test_a_quick_move_into_a_long_hold_stays_smooth():
    # Keys at 1, 5, 9 then 61, 97: the pyramid would extrapolate the 4-frame segments 13 times over, around
    # the sphere; those segments are the spherical Bezier with the same tangents. Smooth (C1) throughout.
    times = np.array([1.0, 5.0, 9.0, 61.0, 97.0])
    q = to_wxyz(Rotation.from_rotvec(np.outer(np.radians([0, 40, 80, 120, 170]), [0, 0, 1])))
    s = np.linspace(1, 97, 96 * 40 + 1)
    got = rotblend.resample(times, q, s)
    assert angle_between(got, reference.resample(times, q, s, "geodesic", "catmull_rom", "time")).max() < 1e-9
    c = rotblend.compare(s, got, got, times)
    speed = c["speed_blender"]["per_interval"]
    assert c["speed_blender"]["max_acceleration"] < 2.0  # degrees per frame^2; no spike anywhere
    for k in times[1:-1]:  # the speed is continuous through each key
        n = int(np.searchsorted(s, k))
        assert abs(speed[n] - speed[n - 1]) < 0.05, k


step_angles = st.one_of(st.floats(0, np.pi), st.floats(0, 1e-9), st.floats(np.pi - 1e-9, np.pi))


@settings(max_examples=80, deadline=None)
@given(st.lists(st.tuples(st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-3),
                          step_angles), min_size=1, max_size=6),
       st.sampled_from(PAIRS), st.sampled_from(rotblend.KNOTS))
# found by Debian 13's Hypothesis: euler near gimbal lock lost 2.5e-10 at a key (native/include/rotblend/euler.hpp)
@example(steps=[([1.0, 0.0, 1.0], 3.1415926525897935), ([0.0, 0.0, 1.0], 1.0)], pair=("euler", "linear"),
         knots="uniform")
def test_key_steps_near_0_and_pi_stay_rotations_and_interpolating_schemes_hit_the_keys(steps, pair, knots):
    method, scheme = pair
    rot = [Rotation.identity()]
    for axis, a in steps:  # each key turns from the previous by a (possibly ~0 or ~pi) about axis
        rot.append(rot[-1] * Rotation.from_rotvec(a * np.asarray(axis) / np.linalg.norm(axis)))
    q = to_wxyz(Rotation.concatenate(rot))
    times = np.arange(len(q), dtype=float) * 1.5
    s = np.linspace(-1, times[-1] + 1, 61)
    r = rotblend.resample(times, q, s, method=method, scheme=scheme, knots=knots)
    m = as_rotation(r).as_matrix()
    assert np.isfinite(r).all()
    assert np.abs(np.einsum("nij,nkj->nik", m, m) - np.eye(3)).max() < 1e-12
    assert np.abs(np.linalg.det(m) - 1).max() < 1e-12
    if scheme != "bspline":
        at_keys = rotblend.resample(times, q, times, method=method, scheme=scheme, knots=knots)
        sign = np.where(np.sum(at_keys * q, axis=1) < 0, -1.0, 1.0)[:, None]
        assert np.abs(at_keys - sign * q).max() < 1e-12


@pytest.mark.parametrize("scheme", ["catmull_rom", "squad"])
@pytest.mark.parametrize("spread", [40, 170])
def test_dense_segments_and_large_tangents_match_the_reference(scheme, spread):
    # 300 samples per segment, in runs of eight through the AVX2 kernel. Keys far from frame 0, up to
    # `spread` degrees apart and unevenly timed: some tangents turn more than 180 degrees over a third
    # of a segment, and the control points (squad's inner points) keep their key's sign along them
    rng = np.random.default_rng(spread)
    times = 500.0 + np.cumsum(np.r_[0.0, rng.uniform(0.5, 6.0, 9)])
    q = to_wxyz(Rotation.from_rotvec(np.cumsum(rng.normal(size=(10, 3)) * np.radians(spread) / np.sqrt(3), axis=0)))
    s = np.concatenate([np.linspace(a, b, 300, endpoint=False) for a, b in zip(times[:-1], times[1:])])
    for knots in rotblend.KNOTS:
        got = rotblend.resample(times, q, s, scheme=scheme, knots=knots)
        want = reference.resample(times, q, s, "geodesic", scheme, knots)
        assert angle_between(got, want).max() < 1e-12, knots
        assert np.abs(np.linalg.norm(got, axis=1) - 1).max() < 1e-14


@pytest.mark.parametrize("scheme", ["catmull_rom", "squad"])
@pytest.mark.parametrize("knots", rotblend.KNOTS)
def test_clamped_tangents_match_the_reference(scheme, knots):
    # uneven keys, fast and slow segments side by side: many tangents reach past their balls, and the
    # reference finds each one's nearest in both balls by a general constrained minimiser
    rng = np.random.default_rng(7)
    times = np.cumsum(np.r_[1.0, rng.choice([0.5, 1.0, 8.0], 11)])
    q = to_wxyz(Rotation.from_rotvec(np.cumsum(rng.normal(size=(12, 3)) * 0.9, axis=0)))
    s = np.linspace(times[0], times[-1], 2001)
    got = rotblend.resample(times, q, s, scheme=scheme, knots=knots, tangents="clamped")
    want = reference.resample(times, q, s, "geodesic", scheme, knots, tangents="clamped")
    assert angle_between(got, want).max() < 1e-8
    own = rotblend.resample(times, q, s, scheme=scheme, knots=knots)
    assert angle_between(got, own).max() > 0.05  # the clamp moved the curve: the check above is not vacuous
    assert rotblend.TANGENTS == ("scheme", "clamped")
    with pytest.raises(ValueError, match="tangents"):
        rotblend.resample(times, q, s, tangents="free")
