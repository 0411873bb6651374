"""scipy's Rotation and scalar-last quaternions at the package's door (rotblend._rotations), against
scipy itself: the same rotations whichever way they come in, and back the way they came."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation, Slerp

import rotblend

KEYS = Rotation.from_rotvec(np.random.default_rng(5).normal(size=(6, 3)))
TIMES = np.array([0.0, 2.0, 3.0, 7.0, 8.0, 12.0])
SAMPLES = np.linspace(-1.0, 13.0, 113)


def scalar_first(r):
    return np.roll(r.as_quat(), 1, axis=-1)


def angle(a, b):
    return (a.inv() * b).magnitude()


def test_a_rotation_handed_over_comes_back_a_rotation_and_matches_scipys_slerp():
    out = rotblend.resample(TIMES, KEYS, SAMPLES, scheme="linear")
    assert isinstance(out, Rotation) and len(out) == len(SAMPLES)
    inside = (SAMPLES >= TIMES[0]) & (SAMPLES <= TIMES[-1])
    assert angle(out[inside], Slerp(TIMES, KEYS)(SAMPLES[inside])).max() < 1e-12
    # outside the keys rotblend holds the end rotations
    assert angle(out[SAMPLES < 0], KEYS[[0] * int((SAMPLES < 0).sum())]).max() < 1e-12


def test_the_three_ways_in_give_one_rotation():
    arrays = rotblend.resample(TIMES, scalar_first(KEYS), SAMPLES)
    last = rotblend.resample(TIMES, KEYS.as_quat(), SAMPLES, scalar_first=False)
    rotations = rotblend.resample(TIMES, KEYS, SAMPLES)
    assert np.array_equal(np.roll(arrays, -1, axis=-1), last)  # the numbers reordered, nothing else
    assert angle(rotations, Rotation.from_quat(last)).max() < 1e-12
    assert angle(rotblend.resample(TIMES, KEYS, TIMES), KEYS).max() < 1e-12  # through the keys


def test_keyword_and_positional_rotations_and_the_small_functions():
    a, b = KEYS[0], KEYS[3]
    assert angle(rotblend.slerp(a, b, 0.25), Slerp([0, 1], KEYS[[0, 3]])([0.25])[0]) < 1e-12
    assert angle(rotblend.quat_mul(p=a, q=b), a * b) < 1e-12
    assert np.allclose(rotblend.rotation_angles(KEYS[:3], KEYS[3:]), angle(KEYS[:3], KEYS[3:]), atol=1e-12)
    assert np.allclose(rotblend.quat_to_matrix(a), a.as_matrix(), atol=1e-14)
    m = rotblend.matrix_to_quat(b.as_matrix(), scalar_first=False)
    assert angle(Rotation.from_quat(m), b) < 1e-12
    e = rotblend.quats_to_eulers(KEYS, "XYZ")  # rotblend's XYZ is Blender's: extrinsic x, then y, then z
    assert angle(Rotation.from_euler("xyz", e), KEYS).max() < 1e-12
    q = rotblend.eulers_to_quats(e, "XYZ", scalar_first=False)
    assert angle(Rotation.from_quat(q), KEYS).max() < 1e-12


def test_scalar_last_input_that_is_no_quaternion_is_refused_by_name():
    with pytest.raises(rotblend.InputError, match="key_quats"):
        rotblend.resample(TIMES, np.zeros((6, 3)), SAMPLES, scalar_first=False)
    with pytest.raises(rotblend.InputError, match="key_quats"):
        rotblend.resample(TIMES, KEYS[:2], SAMPLES)  # two rotations for six key times
