"""rotblend.compare against scipy and numpy."""
import gc
import re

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
            pairs = inside[:-1] & inside[1:]  # two intervals inside the segment: its acceleration, no corner
            assert r[name]["segment_acceleration"][k] == pytest.approx(accel[pairs].max())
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


def _same(x, y):
    """compare's dicts alike, value for value (NaN equal to NaN)."""
    if isinstance(x, dict):
        return x.keys() == y.keys() and all(_same(x[k], y[k]) for k in x)
    return np.array_equal(np.asarray(x, float), np.asarray(y, float), equal_nan=True)


def test_compare_many_gives_each_case_compares_result():
    cases = []
    for seed, S in ((1, 300), (2, 7), (3, 1200)):  # short and long ones (a long one splits over the cores)
        frames, a, b = curves(seed, S)
        keys = frames[:: max(S // 6, 1)]
        cases.append(dict(frames=frames, blender_quats=a, rebaked_quats=-2 * b, key_frames=keys,
                          key_quats=a[:: max(S // 6, 1)], raw_quats=a, raw_key_quats=a[:: max(S // 6, 1)]))
    cases.append(dict(frames=cases[0]["frames"], blender_quats=cases[0]["blender_quats"],
                      rebaked_quats=cases[0]["rebaked_quats"], key_frames=cases[0]["key_frames"],
                      raw_eulers=np.zeros((300, 3))))
    pending = rotblend.compare_many(cases)
    assert len(pending) == len(cases) and 0 <= pending.done <= len(cases)
    got = pending.result()
    assert len(got) == len(cases) and pending.done == len(cases) and pending.wait(0.0) and pending.ended().all()
    for case, r in zip(cases, got):
        assert _same(r, rotblend.compare(**case))
    assert pending.result() is got  # collected again: the same list (the series moved into it once)
    copies = [{k: (np.copy(v) if isinstance(v, np.ndarray) else v) for k, v in r["deviation"].items()} for r in got]
    del pending
    gc.collect()
    for r, c in zip(got, copies):  # the series own their memory: they outlive what made them
        assert _same(r["deviation"], c)
    for r, s in zip(rotblend.compare_many(cases, all_cores=True).result(), got):  # on all cores, the same
        assert _same(r, s)
    assert rotblend.compare_many([]).result() == []


def test_compare_many_takes_compares_arguments_by_name_and_may_be_dropped_unread():
    names = re.findall(r"(\w+): ", rotblend.compare.__doc__.split("->")[0])
    assert names[:4] == ["frames", "blender_quats", "rebaked_quats", "key_frames"] and len(names) == 10
    frames, a, b = curves(4, S=20000)
    full = dict(frames=frames, blender_quats=a, rebaked_quats=b, key_frames=frames[::100], key_quats=a[::100],
                blender_at_keys=a[::100], rebaked_at_keys=b[::100], raw_quats=a, raw_key_quats=a[::100],
                raw_eulers=np.zeros((20000, 3)))
    assert sorted(full) == sorted(names)
    assert _same(rotblend.compare_many([full]).result()[0], rotblend.compare(**full))
    pending = rotblend.compare_many([full] * 4)  # still measuring when dropped: it waits, then ends
    del pending
    gc.collect()


def test_compare_many_checks_every_case_at_once():
    frames, a, b = curves(S=5)
    good = dict(frames=frames, blender_quats=a, rebaked_quats=b, key_frames=frames[[0, 4]])
    with pytest.raises(ValueError, match=r"cases\[1\]: blender_quats\[3\] is a zero quaternion"):
        rotblend.compare_many([good, dict(good, blender_quats=np.vstack([a[:3], [[0, 0, 0, 0]], a[4:]]))])
    with pytest.raises(ValueError, match=r"cases\[0\]: key_quats: expected shape \(2, 4\), got \(5, 4\)"):
        rotblend.compare_many([dict(good, key_quats=a)])
    with pytest.raises(ValueError, match=r"cases\[0\]: frames\[2\] is not greater than frames\[1\]"):
        rotblend.compare_many([dict(good, frames=np.array([0.0, 1, 1, 2, 3]))])
    with pytest.raises(ValueError, match=r"cases\[0\]: raw_eulers\[0\] has a value that is not finite"):
        rotblend.compare_many([dict(good, raw_eulers=np.full((5, 3), np.nan))])
    with pytest.raises(ValueError, match=r"cases\[0\]: needs 'key_frames'"):
        rotblend.compare_many([{k: v for k, v in good.items() if k != "key_frames"}])
    with pytest.raises(ValueError, match=r"cases\[0\]: compare has no argument 'frame'"):
        rotblend.compare_many([dict(good, frame=frames)])
    with pytest.raises(ValueError, match=r"cases\[1\]: expected a dict"):
        rotblend.compare_many([good, frames])
    with pytest.raises(ValueError, match=r"cases: expected a list"):
        rotblend.compare_many(good)
