"""What the animator meant, through the Python module: turns, kinds, progress and cycles in resample,
rotblend.read_playback and rotblend.to_channels, against scipy (an independent implementation)."""
import numpy as np
import pytest
import rotblend
from scipy.spatial.transform import Rotation


def wxyz(r):
    return r.as_quat()[..., [3, 0, 1, 2]]


def rot(q):
    return Rotation.from_quat(np.asarray(q)[..., [1, 2, 3, 0]])


def test_linear_segments_follow_their_turns_however_large():
    rng = np.random.default_rng(4)
    turns = rng.normal(size=(4, 3))
    turns *= (np.array([0.5, 3.5, 7.0, 13.0]) / np.linalg.norm(turns, axis=1))[:, None]  # up to two turns
    keys = [Rotation.from_rotvec(rng.normal(size=3))]
    for w in turns:
        keys.append(keys[-1] * Rotation.from_rotvec(w))
    kt = np.array([0.0, 3.0, 4.0, 9.0, 10.0])
    st = np.linspace(0, 10, 401)
    got = rotblend.resample(kt, wxyz(Rotation.concatenate(keys)), st, turns=turns, kinds=["linear"] * 4)
    k = np.clip(np.searchsorted(kt, st, side="right") - 1, 0, 3)
    u = (st - kt[k]) / (kt[k + 1] - kt[k])
    want = Rotation.concatenate([keys[i] * Rotation.from_rotvec(f * turns[i]) for i, f in zip(k, u)])
    assert (rot(got).inv() * want).magnitude().max() < 1e-9


def test_read_playback_gives_back_the_turn_and_the_timing_of_a_one_axis_path():
    axis = np.array([0.48, 0.6, 0.64])
    t = np.linspace(0, 12, 481)
    timing = np.sin(0.5 * np.pi * t / 12) ** 2  # an ease in and out
    start = Rotation.from_euler("xyz", [0.3, -0.2, 1.0])
    path = start * Rotation.from_rotvec(np.outer(9.0 * timing, axis))  # 9 rad: 1.4 turns
    reading = rotblend.read_playback(np.array([0.0, 12.0]), t, wxyz(path), timing[:, None])
    assert np.allclose(reading["turns"][0], 9.0 * axis, atol=1e-9)
    assert reading["on_arc"][0] and reading["tracked"][0] and not reading["coarse"][0]
    assert np.allclose(reading["arc_progress"][:-1], timing[:-1], atol=1e-9)
    assert np.allclose(reading["chord_progress"][:-1], timing[:-1], atol=1e-12)


def test_coarse_segments_are_those_with_a_step_over_45_degrees_as_read_playback_finds():
    rng = np.random.default_rng(8)
    t = np.arange(41.0)
    steps = Rotation.from_rotvec(rng.normal(size=(40, 3)) * np.repeat([0.05, 0.3, 0.05, 0.35], 10)[:, None])
    path = [Rotation.identity()]
    for s in steps:
        path.append(path[-1] * s)
    q = wxyz(Rotation.concatenate(path)) * rng.choice([-1, 1], size=(41, 1)) * rng.uniform(0.5, 2, (41, 1))
    kt = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    k = np.repeat(np.arange(4), 10)  # the segment of each step
    over = (rot(q[1:]) * rot(q[:-1]).inv()).magnitude() > np.pi / 4  # scipy's angle of each step
    want = np.array([over[k == i].any() for i in range(4)])
    assert want.tolist() == [False, True, False, True]
    got = rotblend.coarse_segments(kt, t, q)
    assert got.dtype == bool and got.tolist() == want.tolist()
    assert got.tolist() == rotblend.read_playback(kt, t, q, q)["coarse"].tolist()
    with pytest.raises(ValueError, match=r"key_times\[1\] = 9.5.* is not one of path_times"):
        rotblend.coarse_segments([0.0, 9.5], t, q)
    with pytest.raises(ValueError, match=r"path_quats\[3\] is not a finite, non-zero quaternion"):
        rotblend.coarse_segments(kt, t, np.where(np.arange(41)[:, None] == 3, 0.0, q))
    with pytest.raises(ValueError, match=r"path_times\[2\] is not finite and at least 1e-9 after"):
        rotblend.coarse_segments(kt, np.where(t == 2, 1.0, t), q)


def test_to_channels_keeps_each_keys_euler_branch():
    z = np.radians(np.arange(0, 1081, 15.0))
    q = wxyz(Rotation.from_euler("xyz", np.stack([0.2 + 0 * z, 0 * z, z], 1)))
    key_at = np.array([0, 24, 72])
    key_values = np.array([[0.2, 0, 0], [0.2, 0, np.radians(360)], [0.2, 0, np.radians(1080)]])
    values, signs, _ = rotblend.to_channels(q, "XYZ", key_at=key_at, key_values=key_values)
    assert np.allclose(values[:, 2], z, atol=1e-9) and np.allclose(values[:, 0], 0.2)
    assert (signs == 1).all()
    # the same rotations in the other Euler branch at the middle key: the samples after it follow it
    other = np.array([[0.2 - np.pi, np.pi, np.radians(360) + np.pi]])
    values, _, continued = rotblend.to_channels(q, "XYZ", key_at=key_at[1:2], key_values=other)
    assert np.allclose(values[24], other[0], atol=1e-9)
    assert (rot(rotblend.eulers_to_quats(values, "XYZ")).inv() * rot(q)).magnitude().max() < 1e-9  # same rotations
    # the jump onto the key's branch: there, and only there, the sample continued from the one before
    jumped = np.flatnonzero((continued != values).any(axis=1))
    assert list(jumped) == [24]
    assert np.allclose(continued[24], [0.2, 0, np.radians(360)], atol=1e-9)
    assert (rot(wxyz(Rotation.from_euler("xyz", continued))).inv() * rot(q)).magnitude().max() < 1e-9


def test_to_channels_continues_across_a_jump_onto_the_reference_solution():
    # XYZ through Y = 90 degrees; the reference (the replaced curves) is on the other solution after it
    t = np.linspace(0, 1, 41)
    angles = np.stack([0.3 + 0.5 * t, np.radians(70.5 + 40 * t), -0.2 + 0.3 * t], 1)  # never at the lock
    q = wxyz(Rotation.from_euler("xyz", angles))
    principal = np.unwrap(Rotation.from_euler("xyz", angles).as_euler("xyz"), axis=0)  # Y within +-90 degrees
    values, _, continued = rotblend.to_channels(q, "XYZ", reference=principal)
    jumped = np.flatnonzero((continued != values).any(axis=1))
    assert len(jumped) == 1 and np.allclose(values, principal, atol=1e-9)
    s = jumped[0]
    assert np.degrees(angles[s - 1, 1]) < 90 < np.degrees(angles[s, 1])
    assert np.allclose(continued[s], angles[s], atol=1e-9)  # the path's own angles, on through 90
    assert (rot(wxyz(Rotation.from_euler("xyz", continued))).inv() * rot(q)).magnitude().max() < 1e-9


def test_to_channels_continues_each_sample_from_the_one_before_as_quats_to_eulers_would():
    # samples near random references jump at almost every sample; a third of them at gimbal lock,
    # where the angles continued from the sample before depend on its first angle, not the reference's
    rng = np.random.default_rng(5)
    angles = rng.uniform(-3, 3, (60, 3))
    angles[::3, 1] = np.pi / 2 * rng.choice([-1, 1], 20)
    q = wxyz(Rotation.from_euler("xyz", angles))
    reference = rng.uniform(-6, 6, (60, 3))
    values, _, continued = rotblend.to_channels(q, "XYZ", reference=reference)
    for s in range(60):  # (quats_to_eulers takes q as it is, to_channels normalized: 1e-12)
        assert np.allclose(values[s], rotblend.quats_to_eulers(q[s:s + 1], "XYZ", compatible=reference[s])[0],
                           rtol=0, atol=1e-12)
        if s == 0:
            continue
        from_prev = rotblend.quats_to_eulers(q[s:s + 1], "XYZ", compatible=values[s - 1])[0]
        jumped = np.abs(from_prev - values[s]).max() >= 1e-6
        assert np.allclose(continued[s], from_prev if jumped else values[s], rtol=0, atol=1e-12)
    assert 30 < ((continued != values).any(axis=1)).sum() < 60


def test_a_cycle_is_seamless_in_angular_velocity():
    rng = np.random.default_rng(2)
    keys = Rotation.from_rotvec(rng.normal(size=(5, 3)))
    kq = wxyz(keys)
    kq[-1] = kq[0]
    kt = np.array([0.0, 4.0, 8.0, 12.0, 16.0])
    h = 1e-4
    out = rotblend.resample(kt, kq, [16 - h, 16.0, 0.0, h], cyclic=True)
    r = rot(out)
    into, out_of = (r[0].inv() * r[1]).as_rotvec() / h, (r[2].inv() * r[3]).as_rotvec() / h
    assert np.linalg.norm(into - out_of) < 1e-3 * np.linalg.norm(into)
    plain = rot(rotblend.resample(kt, kq, [16 - h, 16.0, 0.0, h]))
    a, b = (plain[0].inv() * plain[1]).as_rotvec() / h, (plain[2].inv() * plain[3]).as_rotvec() / h
    assert np.linalg.norm(a - b) > 0.05 * np.linalg.norm(a)  # without cyclic the seam has a corner


@pytest.mark.parametrize("kwargs,message", [
    (dict(kinds=["curve", "wobbly"]), "kinds: unknown kind 'wobbly'"),
    (dict(kinds=[0]), r"kinds: expected shape \(2,\)"),
    (dict(turns=np.zeros((2, 2))), r"turns: expected shape \(2, 3\)"),
    (dict(turns=np.array([[0, 0, 1.0], [0, 0, 0]])), r"turns\[0\] does not take key_quats\[0\] to the next key"),
    (dict(progress=[np.inf, 0, 0]), r"progress\[0\] is infinite"),
    (dict(cyclic="yes"), "cyclic: expected True, False"),
])
def test_bad_intent_is_a_value_error_naming_it(kwargs, message):
    kq = wxyz(Rotation.from_rotvec([[0, 0, 0], [0, 0, 0.5], [0, 0.5, 0.5]]))
    with pytest.raises(ValueError, match=message):
        rotblend.resample([0.0, 1.0, 2.0], kq, [0.0, 0.5, 1.5], **kwargs)


def test_bad_playback_and_channels_input_is_a_value_error():
    t = np.linspace(0, 1, 5)
    q = np.tile([1.0, 0, 0, 0], (5, 1))
    with pytest.raises(ValueError, match=r"key_times\[1\] = 0.9.* is not one of path_times"):
        rotblend.read_playback(np.array([0.0, 0.9]), t, q, np.zeros((5, 1)))
    with pytest.raises(ValueError, match=r"path_quats: expected shape \(5, 4\)"):
        rotblend.read_playback(np.array([0.0, 1.0]), t, q[:4], np.zeros((5, 1)))
    with pytest.raises(ValueError, match=r"key_at\[1\] = 1: sample indices must increase"):
        rotblend.to_channels(q, "XYZ", key_at=[2, 1], key_values=np.zeros((2, 3)))
    with pytest.raises(ValueError, match="mode: unknown"):
        rotblend.to_channels(q, "QXZ")
    with pytest.raises(ValueError, match=r"key_values\[1\] has a value that is not finite and within 1e6"):
        rotblend.to_channels(q, "XYZ", key_at=[0, 3], key_values=[[0, 0, 0], [0, 2e6, 0]])
    with pytest.raises(ValueError, match=r"reference: only Euler channels take a reference"):
        rotblend.to_channels(q, "QUATERNION", reference=np.zeros((5, 4)))
    with pytest.raises(ValueError, match=r"quats\[2\] is a zero quaternion"):
        rotblend.to_channels(np.vstack([q[:2], [[0, 0, 0, 0]]]), "XYZ")


@pytest.mark.parametrize("key_times,method,scheme", [([-142.9, -99.98, -79.54, -64.27, 1e308], "expmap", "bspline"),
                                                    ([-0.012, -0.007, 1e308], "geodesic", "squad")])
def test_keys_spanning_past_what_the_arithmetic_holds_are_a_clear_error(key_times, method, scheme):
    # two of the inputs that gave NaN (issue 14): the phantom keys' knots overflowed
    kq = wxyz(Rotation.from_rotvec(np.outer(np.arange(len(key_times)), [0.1, 0.2, 0.3])))
    with pytest.raises(ValueError, match="key_times: the keys span .* too wide to place the phantom keys"):
        rotblend.resample(key_times, kq, [0.0], method=method, scheme=scheme)


@pytest.mark.parametrize("method,scheme,knots", [
    ("geodesic", "catmull_rom", "time"), ("geodesic", "squad", "time"), ("geodesic", "c2", "time"),
    ("geodesic", "catmull_rom", "uniform"), ("quaternion", "catmull_rom", "time"), ("expmap", "catmull_rom", "time")])
def test_a_run_takes_the_velocity_asked_for_where_it_meets_a_kept_segment(method, scheme, knots):
    # linear | curve | curve | linear: the runs' ends at keys 1 and 3 continue the velocities given
    # there (radians per frame, in each key's own frame), as scipy reads them off the curve on either side
    rng = np.random.default_rng(12)
    keys = Rotation.from_rotvec(rng.normal(0, 0.8, (5, 3)))
    kt = np.array([0.0, 4.0, 9.0, 15.0, 20.0])
    velocities = np.full((5, 3), np.nan)
    velocities[1], velocities[3] = [0.05, -0.1, 0.2], [-0.15, 0.02, 0.08]
    kinds = ["linear", "curve", "curve", "linear"]
    e = 1e-5
    st = np.array([4.0, 4.0 + e, 4.0 + 2 * e, 15.0 - 2 * e, 15.0 - e, 15.0])
    r = rot(rotblend.resample(kt, wxyz(keys), st, method=method, scheme=scheme, knots=knots, kinds=kinds,
                              velocities=velocities))
    out = ((r[0].inv() * r[1]).as_rotvec() * 4 - (r[0].inv() * r[2]).as_rotvec()) / (2 * e)  # second order
    into = ((r[5].inv() * r[4]).as_rotvec() * 4 - (r[5].inv() * r[3]).as_rotvec()) / (-2 * e)
    tol = 1e-6
    assert np.allclose(out, velocities[1], atol=tol * 0.3) and np.allclose(into, velocities[3], atol=tol * 0.3)
    # and the scheme's speed there, as scheme_speeds gives it, is theirs
    speeds = rotblend.scheme_speeds(kt, wxyz(keys), method=method, scheme=scheme, knots=knots, kinds=kinds,
                                    velocities=velocities)
    # its differences: first order
    assert speeds[1, 1] == pytest.approx(np.linalg.norm(velocities[1]), rel=max(tol, 1e-4))
    assert speeds[3, 0] == pytest.approx(np.linalg.norm(velocities[3]), rel=max(tol, 1e-4))
    # without them, the key across the linear segment shapes the tangent: another velocity
    free = rot(rotblend.resample(kt, wxyz(keys), st, method=method, scheme=scheme, knots=knots, kinds=kinds))
    assert not np.allclose((free[0].inv() * free[1]).as_rotvec() / e, velocities[1], atol=0.02)


def test_velocities_are_checked():
    kt, keys = np.array([0.0, 1.0]), np.array([[1.0, 0, 0, 0], [0.9, 0.1, 0, 0]])
    with pytest.raises(ValueError, match=r"velocities\[1\] is neither finite"):
        rotblend.resample(kt, keys, [0.5], velocities=[[np.nan] * 3, [np.nan, 0.0, 0.0]])
    with pytest.raises(ValueError, match="velocities"):
        rotblend.resample(kt, keys, [0.5], velocities=np.zeros((3, 3)))


def test_read_playback_gives_the_velocity_on_each_side_of_a_key():
    # about Z speeding up into key 1 (t^2 / 10 radians, 0.4 a frame there), then about X at 0.3 a frame
    t = np.linspace(0, 4, 161)
    path = Rotation.from_rotvec(np.outer(np.minimum(t, 2) ** 2 / 10, [0, 0, 1])) * \
        Rotation.from_rotvec(np.outer(np.maximum(t - 2, 0) * 0.3, [1, 0, 0]))
    r = rotblend.read_playback(np.array([0.0, 2.0, 4.0]), t, wxyz(path), np.zeros((len(t), 1)))
    assert np.allclose(r["velocity_into"][1], [0, 0, 0.4], atol=1e-9)
    assert np.allclose(r["velocity_out"][1], [0.3, 0, 0], atol=1e-9)
    assert np.isnan(r["velocity_into"][0]).all() and np.isnan(r["velocity_out"][2]).all()
    assert np.allclose(r["velocity_out"][0], [0, 0, 0], atol=1e-9)


def test_blenders_timing_read_a_frame_apart_is_the_timing_read_finely():
    # a path that curves (its axis turns as it goes, its speed eases in and out): path_progress is the
    # angle travelled, and a reading a frame apart, its chords shorter than the arcs, gives the timing of
    # one read at 1/64 frame: each step taken as its arc (the chords over two steps say how far it bends)
    t_fine, t_coarse = np.linspace(0, 10, 641), np.linspace(0, 10, 11)

    def path(t):
        s = 0.5 - 0.5 * np.cos(np.pi * t / 10)
        return Rotation.from_rotvec(np.outer(3.0 * s, [0, 0, 1])) * Rotation.from_rotvec(np.outer(2.0 * s, [1, 0, 0]))
    fine = rotblend.read_playback(np.array([0.0, 10.0]), t_fine, wxyz(path(t_fine)), np.zeros((641, 1)))
    coarse = rotblend.read_playback(np.array([0.0, 10.0]), t_coarse, wxyz(path(t_coarse)), np.zeros((11, 1)))
    at = np.arange(0, 641, 64)[:-1]
    assert np.abs(coarse["path_progress"][:-1] - fine["path_progress"][at]).max() < 2e-5
    chords = np.cumsum(np.r_[0, (path(t_coarse)[:-1].inv() * path(t_coarse)[1:]).magnitude()])
    assert np.abs(chords[:-1] / chords[-1] - fine["path_progress"][at]).max() > 1e-4  # the chords alone: not so
