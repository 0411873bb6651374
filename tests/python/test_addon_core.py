"""The add-on's bpy-free core (addon/core) in plain Python: options, frames, checks, reports, plot."""
import json
import os
import struct
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from addon.core import checks, frames, options, plot, report  # noqa: E402  the source tree's, no bpy needed


def test_option_names_are_rotblends():
    import rotblend
    assert set(options.METHODS) == set(rotblend.METHODS) and set(options.SCHEMES) == set(rotblend.SCHEMES)
    assert set(options.KNOTS) == set(rotblend.KNOTS) and options.ORDERS == rotblend.ORDERS
    d = options.BakeOptions()
    assert (d.method, d.scheme, d.knots, d.order) == ("geodesic", "catmull_rom", "time", "XYZ")


@pytest.mark.parametrize("change,message", [
    (dict(method="slerp"), "method: unknown method 'slerp'"),
    (dict(scheme="squad", method="expmap"), "'squad' works only with method 'geodesic'"),
    (dict(step=0), "step: must be positive"),
    (dict(frame_start=10, frame_end=5), r"frame_end \(5\) is before frame_start \(10\)"),
    (dict(ghost=True, in_place=True), "ghost: plays the original action"),
    (dict(output_mode="EULER"), "output_mode: unknown output_mode 'EULER'"),
])
def test_bad_options(change, message):
    with pytest.raises(options.OptionError, match=message):
        options.BakeOptions(**change).check()


def test_frames():
    assert list(frames.sample_frames(1, 3, 0.5)) == [1, 1.5, 2, 2.5, 3]
    assert list(frames.sample_frames(0, 1, 0.3)) == pytest.approx([0, 0.3, 0.6, 0.9, 1.0])  # the end key too
    assert list(frames.sample_frames(4, 4, 1)) == [4]
    assert list(frames.union_of_key_frames([[1, 5, 9], [1, 3]], 2, 8)) == [3, 5]
    assert list(frames.union_of_key_frames([])) == []


def test_checks_name_target_channel_and_frame():
    v = np.array([[1, 0, 0, 0], [0, 0, 0, 0.0]])
    with pytest.raises(checks.Refusal, match=r"Cube: rotation_quaternion is the zero quaternion .* at frame 7"):
        checks.check_key_values("Cube", "rotation_quaternion", np.array([3.0, 7.0]), v, True)
    checks.check_key_values("Cube", "rotation_axis_angle", np.array([3.0, 7.0]), v, False)  # zero axis: fine
    v[0, 2] = np.inf
    with pytest.raises(checks.Refusal, match=r"Cube: rotation_euler\[2\] is inf at frame 3"):
        checks.check_key_values("Cube", "rotation_euler", np.array([3.0, 7.0]), v[:, :3], False)


def fake_report():
    r = report.new_report(options.BakeOptions(), "0.1.0")
    for n, dev in enumerate((1.5, 9.0)):
        f = [0.0, 1.0, 2.0, 3.0]
        r["targets"].append({"target": f"t{n}", "keys_read": 2, "keys_written": 12, "compare": {
            "max_deviation_deg": dev, "frame_of_max_deviation": 1.0, "speed_ratio_blender": 2.0,
            "speed_ratio_rebaked": 1.0, "max_acceleration_blender": 0.5, "max_acceleration_rebaked": 0.1,
            "long_way_segments": n}, "series": {
            "frames": f, "key_frames": [0.0, 3.0], "deviation_deg": [0, dev, 1, 0],
            "speed_blender_deg_per_frame": [1, 2, 1], "speed_rebaked_deg_per_frame": [1.3, 1.3, 1.3],
            "long_way_segments_at": [0.0] if n else []}})
    return report.finish(r, 0.25)


def test_report_lines_and_json(tmp_path):
    r = fake_report()
    assert r["totals"] == {"targets": 2, "keys_read": 4, "keys_written": 24, "seconds": 0.25}
    assert report.summary_line(r) == "rotblend: baked 2 targets, 4 keys read, 24 keys written in 0.25 s"
    lines = report.compare_lines(r)
    assert lines[2].startswith("t1") and lines[3].startswith("t0")  # worst first
    report.write_json(r, tmp_path / "r.json")
    assert json.load(open(tmp_path / "r.json")) == r


def test_plot_size_and_the_message_without_matplotlib(tmp_path, monkeypatch):
    w, h, drawn = plot.write_plot(fake_report(), tmp_path / "p.png", count=2)
    with open(tmp_path / "p.png", "rb") as f:
        head = f.read(24)
    assert struct.unpack(">II", head[16:24]) == (w, h) == (1200, 520) and drawn == ["t0", "t1"]
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # as in an official Blender build
    with pytest.raises(plot.NoMatplotlib, match="matplotlib is not available.*the JSON report was written"):
        plot.write_plot(fake_report(), tmp_path / "q.png")
    assert not (tmp_path / "q.png").exists()
