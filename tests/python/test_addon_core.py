"""The add-on's bpy-free core (addon/core) in plain Python: options, frames, checks, reports, plot."""
import json
import os
import struct
import sys

import numpy as np
import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from addon.core import checks, frames, options, plot, report, segments, smoothing  # noqa: E402  the source tree's, no bpy needed


def test_option_names_are_rotblends():
    import rotblend
    assert set(options.METHODS) == set(rotblend.METHODS) and set(options.SCHEMES) == set(rotblend.SCHEMES)
    assert set(options.KNOTS) == set(rotblend.KNOTS) and options.ORDERS == rotblend.ORDERS
    d = options.BakeOptions()
    assert (d.method, d.scheme, d.knots, d.order) == ("geodesic", "catmull_rom", "time", "XYZ")


def test_every_option_value_has_a_label():
    # the panel's names: every value of every enum, and none of another
    for name, values in (("method", options.METHODS), ("scheme", options.SCHEMES), ("knots", options.KNOTS),
                         ("timing", options.TIMINGS), ("quaternion_turns", options.QUATERNION_TURNS)):
        assert set(options.LABELS[name]) == set(values), name
        labels = list(options.LABELS[name].values())
        assert len(set(labels)) == len(labels) and all(label[0].isupper() for label in labels)
    assert options.LABELS["timing"]["keys"] != options.LABELS["quaternion_turns"]["keys"]


@pytest.mark.parametrize("change,message", [
    (dict(method="slerp"), "method: unknown method 'slerp'"),
    (dict(scheme="squad", method="expmap"), "'squad' works only with method 'geodesic'"),
    (dict(step=0), "step: must be 0.02 frames or more"),
    (dict(step=0.01), "Blender 4.0 and later merge keys closer than 0.01 frame"),
    (dict(frame_start=10, frame_end=5), r"frame_end \(5\) is before frame_start \(10\)"),
    (dict(ghost=True, in_place=True), "ghost: plays the original action"),
    (dict(output_mode="EULER"), "output_mode: unknown output_mode 'EULER'"),
    (dict(timing="blender"), "timing: unknown timing 'blender'"),
    (dict(quaternion_turns="long"), "quaternion_turns: unknown quaternion_turns 'long'"),
])
def test_bad_options(change, message):
    with pytest.raises(options.OptionError, match=message):
        options.BakeOptions(**change).check()


def test_frames():
    assert list(frames.grid(1, 1, 3, 0.5)) == [1, 1.5, 2, 2.5, 3]
    assert list(frames.grid(0, 0, 1, 0.3)) == pytest.approx([0, 0.3, 0.6, 0.9, 1.0])  # the end key too
    assert list(frames.grid(4, 4, 4, 1)) == [4]
    assert list(frames.grid(15, 10, 20, 2)) == [10, 11, 13, 15, 17, 19, 20]  # on the range's grid, and the ends
    assert frames.sample_count(0, 0, 1e3, 1e-6) == 10 ** 9 + 1  # counted, not made
    assert list(frames.union_of_key_frames([[1, 5, 9], [1, 3]])) == [1, 3, 5, 9]
    assert list(frames.union_of_key_frames([])) == []
    same = np.array([1.0, 2.0, 4.0])  # channels keyed together: the frames once, as np.union1d gives them
    for arrays in ([same, same.copy(), same], [np.array([2.0, 1.0]), np.array([2.0, 1.0])],
                   [np.arange(3), np.arange(3)], [np.zeros(0, int), np.zeros(0, int)], [same, same[:2]]):
        got, want = frames.union(*arrays), np.union1d(np.concatenate(arrays), [])
        assert got.tolist() == want.tolist() and got.dtype == np.concatenate(arrays).dtype and got is not arrays[0]
    keys = np.array([1.0, 10, 20, 30, 40])
    reach, inside, span = frames.in_range(keys, 15, 35)  # the keys inside, and one beyond on each side
    assert reach.tolist() == [10, 20, 30, 40] and inside.tolist() == [False, True, False] and span == (1, 2)
    assert frames.partial_segments(reach, span, 15, 35) == [(15.0, 20.0), (30.0, 35.0)]
    reach, inside, span = frames.in_range(keys)
    assert reach.tolist() == keys.tolist() and inside.all() and span == (0, 4)
    assert frames.partial_segments(reach, span, None, None) == []
    assert frames.in_range(keys, 12, 18)[2] is None  # no key inside: nothing to bake
    assert frames.member(keys, keys).all() and not frames.member(keys, []).any()
    assert frames.member([1, 2, 10, 40, 41], keys).tolist() == [True, False, True, True, False]
    assert frames.member(keys + 1e-9, keys).tolist() == [False] * 5  # exact: no tolerance


def test_checks_name_target_channel_and_frame():
    v = np.array([[1, 0, 0, 0], [0, 0, 0, 0.0]])
    with pytest.raises(checks.Refusal, match=r"Cube: rotation_quaternion is the zero quaternion .* at frame 7"):
        checks.check_key_values("Cube", "rotation_quaternion", np.array([3.0, 7.0]), v, True)
    checks.check_key_values("Cube", "rotation_axis_angle", np.array([3.0, 7.0]), v, False)  # zero axis: fine
    v[0, 2] = np.inf
    with pytest.raises(checks.Refusal, match=r"Cube: rotation_euler\[2\] is inf at frame 3"):
        checks.check_key_values("Cube", "rotation_euler", np.array([3.0, 7.0]), v[:, :3], False)
    v[0, 2] = -2e6
    with pytest.raises(checks.Refusal, match=r"Cube: rotation_euler\[2\] is -2e\+06 at frame 3: beyond 1e\+06"):
        checks.check_key_values("Cube", "rotation_euler", np.array([3.0, 7.0]), v[:, :3], False)


def fake_report():
    r = report.new_report(options.BakeOptions(), "0.1.0")
    for n, dev in enumerate((1.5, 9.0)):
        f = [0.0, 1.0, 2.0, 3.0]
        r["targets"].append({"target": f"t{n}", "keys_read": 2, "keys_written": 12, "compare": {
            "max_deviation_deg": dev, "frame_of_max_deviation": 1.0, "max_corner_blender": 2.0,
            "max_corner_rebaked": None, "max_acceleration_blender": 0.5, "max_acceleration_rebaked": 0.1,
            "hold_drift_blender_deg": None, "hold_drift_rebaked_deg": None, "long_way_segments": n}, "series": {
            "frames": f, "key_frames": [0.0, 3.0], "deviation_deg": [0, dev, 1, 0],
            "speed_blender_deg_per_frame": [1, 2, 1], "speed_rebaked_deg_per_frame": [1.3, 1.3, 1.3],
            "long_way_segments_at": [0.0] if n else []}})
    phases = report.Phases()
    phases.start, phases.last, phases.seconds = 10.0, 10.25, {"plan": 0.2, "report": 0.05}
    return report.finish(r, phases)


def test_the_worst_instant_played_is_in_the_totals_and_the_line():
    r = fake_report()
    r["targets"][0]["subframe"] = {"max_angle_deg": 0.004, "frame": 2.5, "points_per_frame": 16, "bound_deg": 0.01}
    r["targets"][1]["subframe"] = {"max_angle_deg": 0.0091, "frame": 7.0625, "points_per_frame": 16, "bound_deg": 0.01}
    r["skipped"] = [{"target": "x", "why": "no action"}]
    phases = report.Phases()
    phases.start, phases.last = 10.0, 10.25
    r = report.finish(r, phases)
    assert r["totals"]["subframe"] == {"max_angle_deg": 0.0091, "target": "t1", "frame": 7.0625, "points_per_frame": 16}
    assert report.summary_line(r) == ("rotblend: baked 2 targets, 4 keys read, 24 keys written in 0.25 s; Blender "
                                      "plays them within 0.0091 degrees of the rebake at every 1/16 frame (worst: t1, "
                                      "frame 7.0625); 1 skipped: no action")


def test_report_lines_and_json(tmp_path):
    r = fake_report()
    assert r["totals"] == {"targets": 2, "keys_read": 4, "keys_written": 24, "keys_after": 4,
                            "seconds": 0.25, "phase_seconds": {"plan": 0.2, "report": 0.05}}
    phases = report.Phases()
    for name in ("plan", "write"):
        phases.done(name)
    assert list(phases.seconds) == ["plan", "write"] and min(phases.seconds.values()) >= 0
    assert phases.total() == pytest.approx(sum(phases.seconds.values()), abs=1e-3)
    assert report.summary_line(r) == "rotblend: baked 2 targets, 4 keys read, 24 keys written in 0.25 s"
    lines = report.compare_lines(r)
    assert lines[2].startswith("t1") and lines[3].startswith("t0")  # worst first
    report.write_json(r, tmp_path / "r.json")
    assert json.load(open(tmp_path / "r.json")) == r
    # a bake's target that writes nothing is said to have nothing to mend, in the line
    r["targets"][0]["written_channels"], r["targets"][1]["written_channels"] = 0, 3
    assert report.summary_line(r).endswith("; 1 with nothing to mend (Blender already plays it right)")


def test_plot_size_and_the_message_without_matplotlib(tmp_path, monkeypatch):
    w, h, drawn = plot.write_plot(fake_report(), tmp_path / "p.png", count=2)
    with open(tmp_path / "p.png", "rb") as f:
        head = f.read(24)
    assert struct.unpack(">II", head[16:24]) == (w, h) == (1200, 520) and drawn == ["t0", "t1"]
    monkeypatch.setitem(sys.modules, "matplotlib", None)  # as in an official Blender build
    with pytest.raises(plot.NoMatplotlib, match="matplotlib is not available.*the JSON report was written"):
        plot.write_plot(fake_report(), tmp_path / "q.png")
    assert not (tmp_path / "q.png").exists()


def test_what_each_segments_moving_channels_say():
    frames = np.array([0.0, 10.0, 20.0, 30.0, 40.0])
    bezier, ease = 2, 12  # Blender's codes for BEZIER and SINE
    channels = [(frames, [0, 1, bezier, bezier, 0]), (frames[[0, 2, 3, 4]], [1, 1, ease, 1]), None]
    moving = np.array([[True, False, False], [True, True, False], [False, False, False], [True, True, True]])
    # segment 0: X alone moves, CONSTANT; 1: X LINEAR and Y LINEAR (Y's key at 0 governs); 2: none;
    # 3: X BEZIER, Y SINE: both curves (the third channel has no F-curve and never counts)
    assert list(segments.channel_kinds(segments.governing(frames, channels), moving)) == \
        ["constant", "linear", "hold", "curve"]
    moving[1, 1], channels[1] = True, (frames[[0, 2, 3, 4]], [0, 1, ease, 1])
    assert segments.channel_kinds(segments.governing(frames, channels), moving)[1] == "mixed"  # LINEAR X, CONSTANT Y
    # against the definition, for random codes (easing ones too) and motion
    rng = np.random.default_rng(4)
    names = {0: "constant", 1: "linear"}
    for _ in range(30):
        keyed = np.arange(12.0)
        codes = [(keyed, rng.integers(0, 14, 12)) for _ in range(3)] + [None]
        moves = rng.random((11, 4)) < 0.5
        said = [{names.get(int(codes[c][1][k]), "curve") for c in range(3) if moves[k, c]} for k in range(11)]
        want = ["hold" if not s else s.pop() if len(s) == 1 else "mixed" for s in said]
        assert list(segments.channel_kinds(segments.governing(keyed, codes), moves)) == want
        bits = segments.kind_bits(segments.governing(keyed, codes), moves)  # what a plan holds, named alike
        assert list(segments.kind_names(bits)) == want
        for name in ("hold", "constant", "linear", "curve", "mixed"):
            assert segments.kind_is(bits, name).tolist() == [w == name for w in want]
    # a channel keyed at every frame governs each segment by its own key, as the search finds, even
    # where two keys lie within the search's 1e-9 (the later one governs both)
    close = np.array([0.0, 5e-10, 1.0, 2.0])
    assert [g.tolist() for g in segments.governing(close, [(close, [1, 2, 0, 1]), (frames, [0, 1, 2, 2, 0])])] == \
        [[2, 2, 0], [0, 0, 0]]
    assert segments.governing(frames, [(frames, [0, 1, 2, 2, 0])])[0].tolist() == [0, 1, 2, 2]


def test_search_is_searchsorted_and_skips_it_for_keys_on_every_frame():
    rng = np.random.default_rng(8)
    keys = np.cumsum(rng.uniform(0.5, 2, 30))
    close = np.array([0.0, 5e-10, 1.0, 2.0])  # two keys within the shift: searched
    for of, at in ((keys, keys), (keys, rng.uniform(0, 40, 25)), (close, close), (keys[:0], keys[:0])):
        for shift in (1e-9, -1e-6, 0.0):
            for side in ("left", "right"):
                assert frames.search(of, at, shift, side).tolist() == np.searchsorted(of, at + shift, side).tolist()


def test_finer_frames_space_each_coarse_segment_as_linspace():
    rng = np.random.default_rng(6)
    for _ in range(30):
        frames = np.cumsum(rng.uniform(0.1, 3, rng.integers(2, 9)))
        path = np.union1d(frames, rng.uniform(frames[0], frames[-1], rng.integers(0, 20)))
        coarse = rng.random(len(frames) - 1) < 0.5
        extra = [np.linspace(frames[k], frames[k + 1], 4 * (np.count_nonzero((path >= frames[k]) &
                                                                             (path <= frames[k + 1])) - 1) + 1)
                 for k in np.flatnonzero(coarse)]
        want = np.concatenate(extra) if extra else []
        assert segments.finer_frames(path, frames, coarse).tolist() == list(want)  # bit for bit


def test_moving_channels_and_keys_among_the_samples():
    frames = np.array([0.0, 1.0, 2.0])
    path = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    values = np.array([[0, 1], [0, 2], [0, 2], [1, 2], [2, 2]], float)
    assert segments.moving_channels(frames, path, values).tolist() == [[False, True], [True, False]]
    # against the definition: some frame of the segment (from its key to the next; any before the
    # first key in the first, any after the last in the last) holds another value than its key
    rng = np.random.default_rng(3)
    for _ in range(50):
        frames = np.cumsum(rng.uniform(0.5, 2, rng.integers(2, 9)))
        path = np.union1d(frames, rng.uniform(frames[0] - 1, frames[-1] + 1, rng.integers(0, 30)))
        values = rng.integers(0, 2, (len(path), 3)).astype(float)  # many holds
        at = np.searchsorted(path, frames)
        want = [[any(values[i, c] != values[at[k], c] for i in range(len(path))
                     if (k == 0 or i >= at[k]) and (k == len(frames) - 2 or i <= at[k + 1])) for c in range(3)]
                for k in range(len(frames) - 1)]
        assert segments.moving_channels(frames, path, values).tolist() == want
    samples = segments.with_keys(np.array([0.0, 8.0]), np.array([0.0, 1.3, 1.3000000001, 8.0]))
    assert samples.tolist() == [0.0, 1.3, 1.3000000001, 8.0]  # keys stay keys, however close
    assert segments.with_keys(np.array([0.0, 1.0000001, 2.0]), np.array([0.0, 1.0, 2.0])).tolist() == [0, 1, 2]
    every = np.arange(5.0)  # a key on every sample: the samples as they are, in an array of their own
    same = segments.with_keys(every, every)
    assert same.tolist() == every.tolist() and same is not every
    assert segments.with_keys(every, every[[0, 2, 4]]).tolist() == every.tolist()
    # a sample nearer a key than Blender 4's merge distance (0.01 frame) would be merged into it
    assert segments.with_keys(np.array([0.0, 0.995, 1.012, 1.02, 2.0]), np.array([0.0, 1.0, 2.0])).tolist() == \
        [0, 1, 1.02, 2]
    # keys on every frame: a third and two thirds into each segment are read too
    inside = segments.inside_every_segment(np.array([0.0, 1.0, 2.0, 2.5, 3.0, 3.5]), np.array([0.0, 1.0, 2.0, 3.5]),
                                           np.array([True, False, True]))  # the middle one LINEAR: known
    assert inside.tolist() == pytest.approx([0, 1 / 3, 2 / 3, 1, 2, 2.5, 3, 3.5])
    for keys in (np.array([0.0, 1.0, 2.0, 4.5]), np.array([1.0, np.nextafter(1.0, 2), 2.0])):  # every sample a key
        thirds = keys[:-1] + np.diff(keys) / 3, keys[:-1] + 2 * np.diff(keys) / 3
        assert segments.inside_every_segment(keys, keys, np.ones(len(keys) - 1, bool)).tolist() == \
            np.union1d(keys, np.concatenate(thirds)).tolist()
    frames_ = np.array([0.0, 1.0, 2.0])
    governed = segments.governing(frames_, [(frames_, [2, 1, 1]), None, (frames_[:1], [0])])
    assert segments.curve_governed(governed, 2).tolist() == [True, False]
    near = segments.near_keys(np.array([0.0, 1.0, 2.0, 2.005]), np.array([True, False, True]))
    # both sides of every key of a timed segment (the segment on the other side untimed or not), a tenth of a
    # short one; nothing before the first key or after the last
    assert near.tolist() == pytest.approx([0.001, 0.999, 1.001, 1.999, 2.0005, 2.0045])


def test_time_warps_are_monotone_and_meet_their_slopes():
    frames = np.array([0.0, 4.0, 20.0])
    timed = np.array([True, True])
    t = np.linspace(0, 20, 2001)
    for a, b in ((0.0, 3.0), (3.0, 0.0), (1.0, 1.0), (0.2, 2.5)):
        slopes = np.array([[a, b], [b, a]])
        w = segments.warped_times(frames, t, slopes, timed)
        assert (np.diff(w) >= -1e-12).all() and w[0] == 0 and w[-1] == 20  # never backwards, keys at keys
        assert w[np.searchsorted(t, 4.0)] == 4.0
        d = np.diff(w) / np.diff(t)
        assert d[0] == pytest.approx(a, abs=0.01) and d[np.searchsorted(t, 4.0)] == pytest.approx(b, abs=0.01)
    assert (segments.warped_times(frames, t, np.full((2, 2), 2.0), np.array([False, False])) == t).all()


def test_key_rate_warps_ask_for_blenders_speed_at_each_key():
    # one segment, timed linearly (rate 1 at both ends): the scheme's curve twice as fast as Blender
    # at the start, and as fast at the end: slopes 0.5 and 1
    frames = np.array([0.0, 10.0])
    path = np.array([0.0, 0.001, 9.999, 10.0])
    progress = path / 10.0
    slopes = segments.key_rate_warps(frames, path, progress, np.array([True]), np.array([1.0, 2.0]),
                                     np.array([[np.nan, 2.0], [2.0, np.nan]]))
    assert slopes[0] == pytest.approx([0.5, 1.0])
    # a scheme standing still at a key (the end of a hold) keeps Blender's rate there; clamped at 3
    slopes = segments.key_rate_warps(frames, path, progress, np.array([True]), np.array([1.0, 100.0]),
                                     np.array([[np.nan, 0.0], [2.0, np.nan]]))
    assert slopes[0] == pytest.approx([1.0, 3.0])


def test_plan_segments_from_bits_follows_the_named_kinds():
    """plan_segments reads kind_bits as the kinds they name would say (untracked turns mixed)."""
    rng = np.random.default_rng(11)
    for _ in range(40):
        n = 30
        bits = rng.integers(0, 8, n).astype(np.uint8)
        reading = {"tracked": rng.random(n) < 0.8, "on_arc": rng.random(n) < 0.5}
        one_axis = rng.random(n) < 0.5
        for timing in ("keys", "scheme"):
            names = np.where(reading["tracked"], segments.kind_names(bits), "mixed")
            still = (names == "constant") | (names == "hold")
            linear = names == "linear"
            on_arc = reading["on_arc"] & reading["tracked"]
            mixed = ~still & ~linear & ((names == "mixed") | ((on_arc | one_axis) & (timing == "keys")))
            codes = np.where(still, segments.STILL, np.where(linear | mixed, segments.LINE, segments.CURVE))
            got = segments.plan_segments(bits, reading, timing, one_axis)
            assert got[0].tolist() == codes.tolist()
            assert got[1].tolist() == (still | (linear & one_axis) | mixed).tolist()
            assert got[2].tolist() == (mixed & on_arc).tolist()
            assert got[3].tolist() == ((codes == segments.CURVE) & (timing == "keys")).tolist()


def test_a_channel_elastic_between_equal_keys_turns_nothing():
    # three segments, two channels: X keyed still under ELASTIC (Blender wobbles it), Y turning; then
    # X turning under ELASTIC; then X still under BEZIER but moving (a bump in its handles)
    moving = np.array([[True, True], [True, False], [True, False]])
    keys = np.array([[0.5, 0.0], [0.5, 1.0], [1.5, 1.0], [1.5, 1.0]])
    elastic, bezier = segments.ELASTIC, segments.BEZIER
    governed = [np.array([elastic, elastic, bezier]), np.array([bezier, bezier, bezier])]
    turning = segments.turning_channels(moving, governed, keys)
    assert turning.tolist() == [[False, True], [True, False], [True, False]]
    assert segments.one_axis(turning, "XYZ").tolist() == [True, True, True]
    assert segments.one_axis(moving, "XYZ").tolist() == [False, True, True]
    assert segments.turning_channels(moving, [None, governed[1]], keys).tolist() == moving.tolist()  # not keyed
    assert not segments.one_axis(turning, "QUATERNION").any()


def test_key_rate_warps_take_each_sides_speed_and_a_timing_coming_back():
    # two segments; Blender leaves key 1 at twice the speed it reaches it (a corner: VECTOR handles),
    # and comes back to key 2 from beyond it (its progress above 1, falling: a negative rate)
    frames = np.array([0.0, 10.0, 20.0])
    path = np.array([0.0, 0.001, 9.999, 10.0, 10.001, 19.999, 20.0])
    progress = np.array([0.0, 1e-4, 1 - 1e-4, 0.0, 1e-4, 1 + 1e-4, np.nan])
    way = np.array([[np.nan, 1.0], [1.0, 1.0], [1.0, np.nan]])  # the curve's mean speed along each segment
    speed = np.array([[1.0, 1.0], [1.0, 2.0], [0.5, 0.5]])
    slopes = segments.key_rate_warps(frames, path, progress, np.array([True, True]), speed, way)
    assert slopes[0] == pytest.approx([1.0, 1.0]) and slopes[1] == pytest.approx([2.0, 0.5])
    # a single speed a key is both sides' (as before)
    one = segments.key_rate_warps(frames, path, progress, np.array([True, True]), speed[:, 1], way)
    assert one[0] == pytest.approx([1.0, 2.0])


def test_a_smoothing_bake_filters_the_steps_and_keeps_what_the_animator_set():
    # keys 0, 10 (a hold to 20), 20 (a step to 30), 30, 40.004 (off its frame, standing in for 40), 50;
    # the range is keys 0 to 50; samples every frame, the points between them at 1/4 frames
    key_frames = np.array([0.0, 10.0, 20.0, 30.0, 40.004, 50.0])
    keep = np.array([False, True, True, False, False])  # the hold and the step are kept
    steps = np.array([False, False, True, False, False])
    grid = np.r_[np.arange(0.0, 40.0), 40.004, np.arange(41.0, 51.0)]
    samples = np.union1d(grid, np.arange(0.0, 50.0, 0.25) + 0.125)
    fine = ~np.isin(samples, grid)
    between, kept = smoothing.points(samples, fine, 0.0, 1.0, key_frames, keep, steps, (0, 5))
    assert np.array_equal(samples[~between], grid)  # the key off its frame stands in for frame 40
    expect = (samples <= 20.0 + 1e-9) & (samples >= 10.0)  # the hold, with the key it ends on
    expect |= (samples >= 20.0) & (samples < 30.0)  # the step, but the key it ends on (the next segment's)
    expect |= (samples == 0.0) | (samples == 50.0)  # the range's ends
    assert np.array_equal(kept, expect)
    with pytest.raises(options.OptionError, match="not both"):
        options.BakeOptions(smooth=6.0, smooth_sigma=2.0).check()
    assert options.BakeOptions(smooth=6.0).smoothing == {"cutoff_hz": 6.0, "order": 4}
    assert options.BakeOptions(smooth_sigma=2.0).smoothing == {"sigma": 2.0}
    assert options.BakeOptions().smoothing is None
