"""rotblend.compare against scipy and numpy."""
import numpy as np
import pytest
from scipy.spatial.transform import Rotation

import rotblend
from reference import as_rotation, to_wxyz


def curves(seed=0, S=200):
    rng = np.random.default_rng(seed)
    frames = np.sort(rng.uniform(0, 50, S))
    a = Rotation.from_rotvec(np.cumsum(rng.normal(0, 0.05, (S, 3)), axis=0))
    b = a * Rotation.from_rotvec(rng.normal(0, 0.2, (S, 3)))
    return frames, to_wxyz(a), to_wxyz(b)


def test_deviation_and_speed_against_scipy():
    frames, a, b = curves()
    key_frames = np.array([frames[0], 10.0, 31.5, frames[-1]])
    r = rotblend.compare(frames, a * 3.0, -b, key_frames)  # any norm and sign
    dev = np.degrees((as_rotation(a).inv() * as_rotation(b)).magnitude())
    assert np.allclose(r["deviation"]["per_frame"], dev, atol=1e-9)
    assert r["deviation"]["max"] == pytest.approx(dev.max()) and r["deviation"]["mean"] == pytest.approx(dev.mean())
    assert r["deviation"]["frame_of_max"] == frames[np.argmax(dev)]
    for name, q in (("speed_blender", a), ("speed_rebaked", b)):
        rot = as_rotation(q)
        speed = np.degrees((rot[:-1].inv() * rot[1:]).magnitude()) / np.diff(frames)
        assert np.allclose(r[name]["per_interval"], speed, atol=1e-9)
        accel = np.abs(np.diff(speed)) / (0.5 * (frames[2:] - frames[:-2]))
        assert r[name]["max_acceleration"] == pytest.approx(accel.max())
        for k in range(3):  # intervals wholly inside each key segment
            inside = (frames[:-1] >= key_frames[k] - 1e-9) & (frames[1:] <= key_frames[k + 1] + 1e-9)
            assert r[name]["segment_ratio"][k] == pytest.approx(speed[inside].max() / speed[inside].min())
        assert r[name]["worst_segment_ratio"] == pytest.approx(max(r[name]["segment_ratio"]))


def test_blender_artifacts_and_key_fidelity():
    frames = np.arange(5.0)
    raw = np.array([[1, 0, 0, 0], [0.8, 0.1, 0, 0], [0.5, 0.5, 0, 0], [-0.7, 0.1, 0, 0], [-1, 0, 0, 0]], float)
    r = rotblend.compare(frames, raw, raw, frames, key_quats=raw, blender_at_keys=raw, rebaked_at_keys=raw[::-1],
                         raw_quats=raw, raw_key_quats=raw,
                         raw_eulers=np.array([[0, 0, 3.1], [0, 0, -3.1], [0, 0, -3], [0, 0, -2.9], [0, 0, -2.8]]))
    assert r["min_norm"] == pytest.approx(np.sqrt(0.5))
    assert list(r["long_way_segments"]) == [2.0]
    assert list(r["euler_jumps"]) == [0.0]
    assert np.allclose(r["key_fidelity_blender"], 0, atol=1e-6)
    assert r["key_fidelity_rebaked"][2] == pytest.approx(0, abs=1e-6) and r["key_fidelity_rebaked"][1] > 1


def test_bad_input():
    frames, a, b = curves(S=5)
    with pytest.raises(ValueError, match=r"frames\[2\] is not greater than frames\[1\]"):
        rotblend.compare([0, 1, 1, 2, 3], a, b, [0, 3])
    with pytest.raises(ValueError, match=r"blender_quats\[3\] is a zero quaternion"):
        rotblend.compare(frames, np.vstack([a[:3], [[0, 0, 0, 0]], a[4:]]), b, [0, 3])
    with pytest.raises(ValueError, match=r"rebaked_quats: expected shape \(5, 4\), got \(4, 4\)"):
        rotblend.compare(frames, a, b[:4], [0, 3])
