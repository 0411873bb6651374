"""The scheme c2 against scipy's RotationSpline (the same formulation: rotation-vector cubics whose
angular rate and acceleration are continuous; with time knots and each end's rate its segment's mean
rate, as scipy's), and its promise: through every key, no jump in angular acceleration."""
import numpy as np
import pytest
import rotblend
from scipy.spatial.transform import Rotation, RotationSpline


def wxyz(r):
    return r.as_quat()[:, [3, 0, 1, 2]]


def hand_keys(seed=3, K=12):
    """Twelve keys as a hand keys them: 20 to 60 degrees apart, 8 to 20 frames apart."""
    rng = np.random.default_rng(seed)
    t = np.cumsum(np.r_[0.0, rng.uniform(8, 20, K - 1)])
    r = [Rotation.identity()]
    for _ in range(K - 1):
        axis = rng.normal(size=3)
        r.append(r[-1] * Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.radians(rng.uniform(20, 60))))
    return t, Rotation.concatenate(r)


def acceleration_jumps(t, keys, scheme, d=1e-3):
    """Degrees per frame^2: the change of angular acceleration across each interior key, from body
    rates on four intervals of d around it."""
    st = np.concatenate([tk + d * np.arange(-2, 3) for tk in t[1:-1]])
    r = Rotation.from_quat(rotblend.resample(t, wxyz(keys), st, "geodesic", scheme)[:, [1, 2, 3, 0]])
    jumps = []
    for k in range(len(t) - 2):
        a = r[5 * k: 5 * k + 5]
        w = [(a[j].inv() * a[j + 1]).as_rotvec() / d for j in range(4)]
        jumps.append(np.degrees(np.linalg.norm((w[3] - w[2]) / d - (w[1] - w[0]) / d)))
    return np.array(jumps)


def test_through_every_key_with_no_acceleration_jump():
    t, keys = hand_keys()
    at = Rotation.from_quat(rotblend.resample(t, wxyz(keys), t, "geodesic", "c2")[:, [1, 2, 3, 0]])
    assert (at * keys.inv()).magnitude().max() < 1e-12
    assert acceleration_jumps(t, keys, "c2").max() < 1e-3
    assert acceleration_jumps(t, keys, "catmull_rom").min() > 0.05  # C1: it jumps at every key


class ConvergedSpline(RotationSpline):
    """scipy's RotationSpline solved until its rates stop changing: it stops after 10 repeats (or a
    change below 1e-9), which for keys far apart leaves its acceleration jumping at the keys."""
    MAX_ITER = 1000
    TOL = 1e-15


def test_matches_rotation_spline_where_it_converges():
    t, keys = hand_keys(seed=9, K=30)
    st = np.linspace(t[0], t[-1], 4001)
    ours = Rotation.from_quat(rotblend.resample(t, wxyz(keys), st, "geodesic", "c2")[:, [1, 2, 3, 0]])
    assert (ours * RotationSpline(t, keys)(st).inv()).magnitude().max() < 1e-9


@pytest.mark.parametrize("seed", range(4))
def test_matches_rotation_spline_solved_to_the_end(seed):
    rng = np.random.default_rng(seed)
    K = 40
    t = np.cumsum(rng.uniform(0.3, 4.0, K))
    r = [Rotation.random(random_state=seed)]
    for _ in range(K - 1):  # up to 170 degrees between keys
        axis = rng.normal(size=3)
        r.append(r[-1] * Rotation.from_rotvec(axis / np.linalg.norm(axis) * np.radians(rng.uniform(0, 170))))
    keys = Rotation.concatenate(r)
    st = np.linspace(t[0], t[-1], 4001)
    ours = Rotation.from_quat(rotblend.resample(t, wxyz(keys), st, "geodesic", "c2")[:, [1, 2, 3, 0]])
    assert (ours * ConvergedSpline(t, keys)(st).inv()).magnitude().max() < 1e-9


def test_geodesic_only():
    t, keys = hand_keys(K=3)
    with pytest.raises(ValueError, match="'c2' works only with method 'geodesic'"):
        rotblend.resample(t, wxyz(keys), t, "quaternion", "c2")
