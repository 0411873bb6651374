"""The lecture's primitives against numpy and scipy."""
import numpy as np
import pytest
import scipy.linalg
from hypothesis import given, settings, strategies as st
from scipy.spatial.transform import Rotation

import rotblend
from reference import as_rotation, to_wxyz

ORDERS = rotblend.ORDERS
unit = st.lists(st.floats(-1, 1), min_size=3, max_size=3).filter(lambda v: np.linalg.norm(v) > 1e-3)
# angles anywhere, and within 1e-9 of 0 and of pi
angles = st.one_of(st.floats(0, np.pi), st.floats(0, 1e-9), st.floats(np.pi - 1e-9, np.pi))


def rotvec(axis, angle):
    axis = np.asarray(axis, float)
    return angle * axis / np.linalg.norm(axis)


def test_cross_hat_vee():
    rng = np.random.default_rng(0)
    for a, b in rng.normal(size=(50, 2, 3)):
        assert np.allclose(rotblend.cross(a, b), np.cross(a, b), atol=1e-15)
        h = rotblend.hat(a)
        assert np.allclose(h @ b, np.cross(a, b), atol=1e-15)
        assert np.allclose(rotblend.vee(h), a)
        assert rotblend.is_skew_symmetric(h) and not rotblend.is_symmetric(h)
        assert rotblend.is_symmetric(h @ h) and not rotblend.is_skew_symmetric(h @ h)
    assert not rotblend.is_symmetric(np.zeros((2, 3)))


def test_quaternion_algebra_against_scipy():
    rng = np.random.default_rng(1)
    for p, q in rng.normal(size=(50, 2, 4)):
        pq = rotblend.quat_mul(p, q)
        assert np.allclose(pq, rotblend.quat_mul_scalar_vector(p, q), atol=1e-14)
        # the product composes rotations as scipy does, and multiplies norms
        assert np.allclose(rotblend.quat_to_matrix(pq), (as_rotation(p) * as_rotation(q)).as_matrix(), atol=1e-13)
        assert np.isclose(rotblend.quat_norm(pq), np.linalg.norm(p) * np.linalg.norm(q))
        assert np.allclose(rotblend.quat_conjugate(p), p * [1, -1, -1, -1])
        assert np.allclose(rotblend.quat_mul(p, rotblend.quat_reciprocal(p)), [1, 0, 0, 0], atol=1e-14)
        assert np.allclose(rotblend.quat_to_matrix(p), as_rotation(p).as_matrix(), atol=1e-14)
        assert np.allclose(rotblend.quat_to_matrix(-p), rotblend.quat_to_matrix(p), atol=1e-15)  # q ~ -q


@settings(max_examples=200, deadline=None)
@given(unit, angles)
def test_matrix_to_quat_is_robust(axis, angle):
    m = Rotation.from_rotvec(rotvec(axis, angle)).as_matrix()
    q = rotblend.matrix_to_quat(m)
    assert q[0] >= 0 and np.isclose(np.linalg.norm(q), 1, atol=1e-15)
    assert np.allclose(rotblend.quat_to_matrix(q), m, atol=1e-13)
    assert abs(abs(q @ to_wxyz(Rotation.from_matrix(m))) - 1) < 1e-13


@settings(max_examples=300, deadline=None)
@given(unit, angles)
def test_so3_exp_log_against_scipy(axis, angle):
    w = rotvec(axis, angle)
    r = rotblend.so3_exp(w)
    assert np.allclose(r, Rotation.from_rotvec(w).as_matrix(), atol=1e-13)
    assert np.allclose(r.T @ r, np.eye(3), atol=1e-12) and abs(np.linalg.det(r) - 1) < 1e-12
    back = rotblend.so3_log(r)
    assert np.allclose(rotblend.so3_exp(back), r, atol=1e-12)  # exp(log R) = R
    if angle < np.pi - 1e-6:  # below pi the log is unique
        assert np.allclose(back, Rotation.from_matrix(r).as_rotvec(), atol=1e-9)
    assert rotblend.is_skew_symmetric(rotblend.hat(back))


def test_axis_angle_and_quaternion_log():
    q = rotblend.axis_angle_to_quat([0, 0, 3], 1.2)
    assert np.allclose(q, to_wxyz(Rotation.from_rotvec([0, 0, 1.2])))
    axis, angle = rotblend.quat_to_axis_angle(q)
    assert np.allclose(axis, [0, 0, 1]) and np.isclose(angle, 1.2)
    assert np.allclose(rotblend.axis_angle_to_quat([0, 0, 0], 1.0), [1, 0, 0, 0])  # Blender: no axis, no turn
    v = rotblend.quat_log(q)
    assert np.allclose(v, [0, 0, 0.6]) and np.allclose(rotblend.quat_exp(v), q)


@pytest.mark.parametrize("order", ORDERS)
def test_euler_against_scipy(order):
    rng = np.random.default_rng(2)
    seq = order.lower()  # Blender 'XYZ' applies X first = scipy's extrinsic 'xyz'
    idx = ["xyz".index(c) for c in seq]
    for _ in range(100):
        e = rng.uniform(-np.pi, np.pi, 3)
        m = rotblend.euler_to_matrix(e, order)
        assert np.allclose(m, Rotation.from_euler(seq, e[idx]).as_matrix(), atol=1e-14)
        assert np.allclose(rotblend.quat_to_matrix(rotblend.euler_to_quat(e, order)), m, atol=1e-14)
        back = rotblend.matrix_to_euler(m, order)
        assert np.allclose(rotblend.euler_to_matrix(back, order), m, atol=1e-12)
        assert np.allclose(back[idx], Rotation.from_matrix(m).as_euler(seq), atol=1e-9)
        # compatible: the angles nearest a previous set 2 pi away
        prev = back + 2 * np.pi * rng.integers(-3, 4, 3) + rng.normal(0, 0.01, 3)
        near = rotblend.matrix_to_euler(m, order, compatible=prev)
        assert np.allclose(rotblend.euler_to_matrix(near, order), m, atol=1e-12)
        assert np.abs(near - prev).max() < 0.05


def test_quats_to_eulers_is_continuous():
    t = np.linspace(0.5, 4 * np.pi, 400)
    rot = Rotation.from_euler("xyz", np.stack([t, 0.3 * np.sin(t), 2 * t], axis=1))
    e = rotblend.quats_to_eulers(to_wxyz(rot), "XYZ", compatible=[4 * np.pi, 0, 0])
    assert np.abs(np.diff(e, axis=0)).max() < 0.1  # no jump of a turn anywhere
    assert np.allclose(e[0], [0.5 + 4 * np.pi, 0.3 * np.sin(0.5), 1.0], atol=1e-12)
    assert np.allclose(Rotation.from_euler("xyz", e).as_matrix(), rot.as_matrix(), atol=1e-12)
    q = rotblend.eulers_to_quats(e, "XYZ")
    assert (np.sum(q[1:] * q[:-1], axis=1) > 0).all()
    assert np.allclose(as_rotation(q).as_matrix(), rot.as_matrix(), atol=1e-12)


def test_axis_angles_are_continuous_through_half_a_turn():
    t = np.linspace(0, 1, 300)
    axis = np.stack([np.cos(t), np.sin(t), 0.2 + 0 * t], axis=1)
    axis /= np.linalg.norm(axis, axis=1)[:, None]
    rot = Rotation.from_rotvec(axis * np.linspace(0.5, 6.0, 300)[:, None])  # through pi, short of 2 pi
    aa = rotblend.quats_to_axis_angles(to_wxyz(rot))
    assert np.abs(np.diff(aa, axis=0)).max() < 0.05
    assert np.allclose(aa[:, 1:], axis, atol=1e-9) and np.allclose(aa[:, 0], np.linspace(0.5, 6.0, 300))
    q = rotblend.axis_angles_to_quats(aa)
    assert np.allclose(as_rotation(q).as_matrix(), rot.as_matrix(), atol=1e-12)


def test_played_quats_are_the_values_but_where_blender_finds_no_length():
    values = np.array([[0.5, -2.0, 0.1, 3.0], [0.0, 0.0, 0.0, 0.0], [1e-30, 0.0, -1e-25, 0.0], [1e-15, 0, 0, 0]])
    got = rotblend.played_quats(values)
    # as they are, bit for bit; Blender's fallback (180 degrees about X) where the squares underflow a float
    assert np.array_equal(got, [[0.5, -2.0, 0.1, 3.0], [0, 1, 0, 0], [0, 1, 0, 0], [1e-15, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"values\[1\] has a value that is not finite"):
        rotblend.played_quats([[1, 0, 0, 0], [np.nan, 0, 0, 0]])
    with pytest.raises(ValueError, match=r"values: expected shape \(N, 4\)"):
        rotblend.played_quats(np.zeros((2, 3)))


def test_general_exp_log_against_scipy_linalg():
    rng = np.random.default_rng(3)
    for n in (1, 2, 3, 4, 6):
        a = rng.normal(size=(n, n))
        assert np.allclose(rotblend.expm(a), scipy.linalg.expm(a), rtol=1e-12, atol=1e-12)
        assert np.allclose(rotblend.expm(np.zeros((n, n))), np.eye(n))
        b = 0.3 * rng.normal(size=(n, n)) + np.eye(n) * 2
        assert np.allclose(rotblend.logm(b), scipy.linalg.logm(b).real, atol=1e-10)
        assert np.allclose(rotblend.expm(rotblend.logm(b)), b, atol=1e-10)
    w = np.array([0.3, -1.2, 2.0])
    assert np.allclose(rotblend.expm(rotblend.hat(w)), rotblend.so3_exp(w), atol=1e-13)
    with pytest.raises(ValueError, match="no real principal logarithm"):
        rotblend.logm(-np.eye(3))
    with pytest.raises(ValueError, match="square"):
        rotblend.expm(np.zeros((2, 3)))


def test_nearest_rotation_against_numpy_svd():
    rng = np.random.default_rng(4)
    for m in rng.normal(size=(50, 3, 3)):
        u, _, vt = np.linalg.svd(m)
        expected = u @ np.diag([1, 1, np.sign(np.linalg.det(u @ vt))]) @ vt
        assert np.allclose(rotblend.nearest_rotation(m), expected, atol=1e-12)


def test_bad_primitive_input_is_a_value_error():
    with pytest.raises(ValueError, match=r"a: expected shape \(3,\), got \(4,\)"):
        rotblend.cross([1, 2, 3, 4], [1, 2, 3])
    with pytest.raises(ValueError, match="q is a zero quaternion"):
        rotblend.quat_reciprocal([0, 0, 0, 0])
    with pytest.raises(ValueError, match="non-finite"):
        rotblend.so3_exp([np.nan, 0, 0])
    with pytest.raises(ValueError, match="dtype"):
        rotblend.hat(["a", "b", "c"])
    with pytest.raises(ValueError, match="unknown Euler order 'XXY'"):
        rotblend.euler_to_matrix([0, 0, 0], "XXY")
