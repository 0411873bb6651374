"""The command line as a pipeline TD drives it: every bad option, path or input ends in exit 2 with
one line, before anything is written, and the input is never touched; every animation of an import
is baked, and the report says which were and which were not."""
import hashlib
import json
import os
import re

import numpy as np
import pytest
from conftest import run_blender, run_cli

BVH = "cmu_131_01.bvh"


def degrees_between(a, b):
    """Per row, the angle between quaternions (q ~ -q), accurate near 0 (not arccos of the dot)."""
    a, b = np.array(a, float), np.array(b, float)
    b *= np.where(np.sum(a * b, axis=1) < 0, -1.0, 1.0)[:, None]
    return np.degrees(4 * np.arctan2(np.linalg.norm(a - b, axis=1), np.linalg.norm(a + b, axis=1)))


def digest(path):
    return hashlib.sha256(open(path, "rb").read()).hexdigest()


def listing(folder):
    return sorted(os.listdir(folder))


def refused(tmp_path, *args, match):
    """rotblend with args: exit 2, one line saying `match`, nothing new in tmp_path."""
    before = listing(tmp_path)
    source = args[1] if os.path.isfile(args[1]) else None
    sha = digest(source) if source else None
    status, text = run_cli(*args, check=False)
    assert sha is None or digest(source) == sha  # the input, untouched
    lines = text.strip().splitlines()
    assert status == 2 and len(lines) == 1, text
    assert lines[0].startswith("rotblend: error: ") and match in lines[0], lines[0]
    assert listing(tmp_path) == before  # no output, no half file, no .blend1


@pytest.fixture
def blend(tmp_path):
    """A small .blend input: the intent issue's scene."""
    path = str(tmp_path / "in.blend")
    run_blender("intent_scene.py", path)
    return path


def test_outputs_that_would_overwrite_the_input_or_a_folder_are_refused(tmp_path, blend, data):
    sha = digest(blend)
    refused(tmp_path, "bake", blend, "-o", blend, "--in-place", match="is the same file as the input")
    refused(tmp_path, "bake", blend, "-o", os.path.join(str(tmp_path), ".", "in.blend"), match="same file as the input")
    os.mkdir(tmp_path / "out.blend")
    refused(tmp_path, "bake", blend, "-o", str(tmp_path / "out.blend"), match="is a directory")
    refused(tmp_path, "bake", blend, "-o", str(tmp_path / "x.blend"), "--report", blend + ".json",
            "--bones", "nope", match="no bone named 'nope'")
    refused(tmp_path, "bake", blend, "-o", str(tmp_path / "x.blend"), "--report", str(tmp_path / "no" / "r.json"),
            match="no folder")
    refused(tmp_path, "compare", os.path.join(data, BVH), "--plot", str(tmp_path / "no" / "p.png"), match="no folder")
    os.symlink("x.blend", tmp_path / "r.json")  # a report that would land on the output
    refused(tmp_path, "bake", blend, "-o", str(tmp_path / "x.blend"), "--report", str(tmp_path / "r.json"),
            match="is the same file as -o")
    refused(tmp_path, "bake", blend, "-o", str(tmp_path / "x.json"), match="must end in .blend")
    assert digest(blend) == sha


@pytest.mark.parametrize("args,match", [
    (["--frame-end", "inf"], "frame_end: must be a finite number"),
    (["--frame-start", "nan"], "frame_start: must be a finite number"),
    (["--step", "inf"], "step: must be a finite number"),
    (["--step", "-1"], "step: must be 0.02 frames or more"),
    (["--step", "1e-6"], "step: must be 0.02 frames or more"),
    (["--bvh-rotate-mode", "FOO"], "argument --bvh-rotate-mode: invalid choice: 'FOO'"),
    (["--rekey", "0"], "rekey: must be 1 or more"),
    (["--max-samples", "0"], "max_samples: must be 1 or more"),
    (["--tolerance", "-0.1"], "tolerance: must be 0 (a key every step) to 10 degrees"),
    (["--tolerance", "11"], "tolerance: must be 0 (a key every step) to 10 degrees"),
    (["--tolerance", "nan"], "tolerance: must be a finite number of degrees"),
    (["--method", "slerp"], "argument --method: invalid choice"),
    (["--frame-start", "30", "--frame-end", "10"], "frame_end (10.0) is before frame_start (30.0)"),
    (["--action", "Walk", "--all-actions"], "not both"),
])
def test_every_bad_option_is_one_line_before_anything_is_read(tmp_path, data, args, match):
    refused(tmp_path, "bake", os.path.join(data, BVH), "-o", str(tmp_path / "x.blend"), *args, match=match)


def test_broken_inputs_say_what_the_importer_said(tmp_path, data):
    (tmp_path / "empty.bvh").write_bytes(b"")
    (tmp_path / "cut.bvh").write_bytes(open(os.path.join(data, BVH), "rb").read()[:3000])
    (tmp_path / "cut.glb").write_bytes(open(os.path.join(data, "Fox.glb"), "rb").read()[:1000])
    (tmp_path / "junk.blend").write_bytes(b"not a blend file")
    for name, match in (("empty.bvh", "the BVH importer says: IndexError"),
                        ("cut.bvh", "the BVH importer says: ValueError: could not convert string to float"),
                        ("cut.glb", "the glTF importer says: Bad GLB"),
                        ("junk.blend", "Blender's file reader says: File format is not supported")):
        path = str(tmp_path / name)
        sha = digest(path)
        refused(tmp_path, "bake", path, "-o", str(tmp_path / "x.blend"), match=f"{path}: cannot be read: {match}")
        assert digest(path) == sha
    refused(tmp_path, "bake", str(tmp_path / "none.bvh"), "-o", str(tmp_path / "x.blend"), match="no such file")
    refused(tmp_path, "bake", str(tmp_path / "x.fbx"), "-o", str(tmp_path / "x.blend"), match="no such file")


def test_a_sample_budget_instead_of_running_out_of_memory(tmp_path, data):
    bvh = os.path.join(data, BVH)
    # 31 bones x 993 frames / 0.02: 1.5 million samples; refused at the target that passes the budget,
    # before its samples are made
    refused(tmp_path, "bake", bvh, "-o", str(tmp_path / "x.blend"), "--step", "0.02", "--max-samples", "1000000",
            match="samples (frames 1-994 every 0.02) would pass the budget of 1,000,000")
    refused(tmp_path, "bake", bvh, "-o", str(tmp_path / "x.blend"), "--bones", "Hips", "--step", "0.5",
            "--max-samples", "1000", match="budget of 1,000")
    # and the points between the samples where the played curve is checked count too (8 to a sample here)
    refused(tmp_path, "bake", bvh, "-o", str(tmp_path / "x.blend"), "--bones", "Hips", "--step", "0.5",
            "--max-samples", "2000", match="samples and points between them, where the played curve is checked")
    status, text = run_cli("bake", bvh, "-o", str(tmp_path / "x.blend"), "--bones", "Hips", "--step", "0.5",
                           "--max-samples", "16000")
    assert "baked 1 target" in text and listing(tmp_path) == ["x.blend"]


def test_in_place_writes_a_new_file_and_never_the_input(tmp_path, blend):
    sha = digest(blend)
    out = str(tmp_path / "out.blend")
    for _ in range(2):  # twice: the second run reads the untouched input again, and replaces the output
        status, text = run_cli("bake", blend, "-o", out, "--in-place", "--report", str(tmp_path / "r.json"))
        r = json.load(open(tmp_path / "r.json"))
        assert r["actions"].get("copies") == [] and all(t["action"] == t["original_action"] for t in r["targets"])
    assert digest(blend) == sha and listing(tmp_path) == ["in.blend", "out.blend", "r.json"]


def test_every_animation_of_a_gltf_file_is_baked(tmp_path, data):
    # Khronos' InterpolationTest: nine animations, each on its own cube, all but one in NLA tracks;
    # three of them rotate (STEP, LINEAR, CUBICSPLINE samplers)
    src = os.path.join(data, "InterpolationTest.glb")
    out, report = str(tmp_path / "it.blend"), str(tmp_path / "it.json")
    status, text = run_cli("bake", src, "-o", out, "--report", report)
    assert "baked 3 targets" in text
    r = json.load(open(report))
    # named after the animation (Blender 3.4 and 4.3 append the object's name, 5.2 does not)
    assert [animation(a) for a in r["actions"]["baked"]] == ["CubicSpline Rotation", "Linear Rotation",
                                                             "Step Rotation"]
    left = {x["action"]: x["why"] for x in r["actions"]["left_out"]}
    assert len(left) == 6 and all(w == "no rotation keys of the chosen targets" for w in left.values())
    before, after = run_blender("actions_facts.py", src), run_blender("actions_facts.py", blend=out)
    for name in ("Cube.004", "Cube.005", "Cube.006"):
        strips = [a for acts in after[name]["strips"].values() for a in acts] + [after[name]["action"]]
        assert any(a.endswith(".rotblend") for a in strips if a), (name, after[name])
    # STEP and one-axis CUBICSPLINE play as they did; LINEAR becomes the constant-speed arc (Blender's
    # per-channel quaternion lerp is off it by about a tenth of a degree here)
    for name, low, high in (("Cube.004", 0, 1e-6), ("Cube.005", 0, 1e-6), ("Cube.006", 0.05, 0.5)):
        for t in before[name]["plays"]:
            deg = degrees_between(before[name]["plays"][t], after[name]["plays"][t]).max()
            assert low <= deg < high, (name, t, deg)


def animation(action_name):
    """The glTF animation an imported action holds: 'Walk' of 'Walk_root' (3.4, 4.3) or 'Walk' (5.2)."""
    return re.sub(r"_(root|Cube\.\d+)$", "", action_name)


def test_actions_named_on_the_command_line(tmp_path, data):
    fox = os.path.join(data, "Fox.glb")
    report = str(tmp_path / "r.json")
    run_cli("compare", fox, "--report", report)
    names = {animation(a): a for a in json.load(open(report))["actions"]["baked"]}
    assert set(names) == {"Survey", "Walk", "Run"}
    run_cli("bake", fox, "-o", str(tmp_path / "w.blend"), "--action", names["Walk"], "--report", report)
    r = json.load(open(report))
    assert r["actions"]["baked"] == [names["Walk"]] and {t["original_action"] for t in r["targets"]} == {names["Walk"]}
    assert {(x["action"], x["why"]) for x in r["actions"]["left_out"]} == {
        (names["Survey"], "not named in --action"), (names["Run"], "not named in --action")}
    refused(tmp_path, "bake", fox, "-o", str(tmp_path / "x.blend"), "--action", "Jump",
            match="no action named 'Jump' on the chosen targets")


def test_one_target_refused_or_held_never_takes_the_others_down(tmp_path):
    src, out, report = str(tmp_path / "in.blend"), str(tmp_path / "out.blend"), str(tmp_path / "r.json")
    run_blender("mixed_scene.py", src)
    status, text = run_cli("bake", src, "-o", out, "--report", report, "--objects", "good,driven", "--objects",
                           "one,linear")
    assert status == 0
    assert "note: refused alone, nothing written for it: driven: rotation_euler[2] has a driver" in text
    assert "note: one: one rotation key (frame 5) in action 'oneAction': a hold, kept as Blender plays it" in text
    summary = text.strip().splitlines()[-1]
    assert summary.startswith("rotblend: baked 2 targets") and "1 skipped: one rotation key" in summary
    assert "1 refused, nothing written for it: driven: rotation_euler[2] has a driver" in summary
    r = json.load(open(report))
    assert [x["target"] for x in r["refused"]] == ["driven"] and sorted(t["target"] for t in r["targets"]) == \
        ["good", "linear"]
    before, after = (run_blender("playback_facts.py", "-10", "45", blend=path) for path in (src, out))
    frames = np.array(before["frames"])
    outside = (frames < 1) | (frames > 30)
    for name in ("driven", "one", "linear", "good"):
        a, b = np.array(before["objects"][name]), np.array(after["objects"][name])
        where = outside if name in ("linear", "good") else slice(None)
        assert degrees_between(a[where], b[where]).max() < 1e-3, name  # beyond the keys, or everywhere
    assert degrees_between(before["objects"]["linear"], after["objects"]["linear"]).max() > 1  # rebaked inside
    # nothing at all to bake: exit 2, one line, nothing written
    refused(tmp_path, "bake", src, "-o", str(tmp_path / "x.blend"), "--objects", "driven,one",
            match="driven: rotation_euler[2] has a driver")


def test_names_with_commas_empty_selections_and_what_turns_an_unbaked_target(tmp_path):
    src, out, report = str(tmp_path / "in.blend"), str(tmp_path / "out.blend"), str(tmp_path / "r.json")
    run_blender("mixed_scene.py", src)
    refused(tmp_path, "bake", src, "-o", out, "--objects", ",", match="objects: no names in ','")
    refused(tmp_path, "bake", src, "-o", out, "--bones", ",,", "--bones", "", match="bones: no names in ',,' ''")
    refused(tmp_path, "bake", src, "-o", out, "--objects", "a,b", match="no object named 'a', 'b' in the scene")
    status, text = run_cli("bake", src, "-o", out, "--report", report, "--objects", "a\\,b", "--objects",
                           "follower,stripped")
    r = json.load(open(report))
    assert [t["target"] for t in r["targets"]] == ["a,b"] and r["targets"][0]["written_channels"] == 3
    why = {x["target"]: x["why"] for x in r["skipped"]}
    assert why["follower"] == ("no action; its constraints turn it (Copy Rotation), and follow what they follow, "
                               "baked or not")
    assert why["stripped"] == ("no action; its NLA strips play 'strippedAction', left out: all_actions "
                               "(--all-actions) or --action NAME bakes them")
    refused(tmp_path, "bake", src, "-o", out, "--objects", "stripped",
            match="actions played in NLA strips only ('strippedAction') are left out")
    status, text = run_cli("bake", src, "-o", out, "--objects", "stripped", "--all-actions")
    assert "baked 1 target" in text


def test_a_file_saved_by_a_newer_blender_is_not_written_back_unless_asked(tmp_path):
    src, out = str(tmp_path / "in.blend"), str(tmp_path / "out.blend")
    run_blender("mixed_scene.py", src)
    data = bytearray(open(src, "rb").read())
    # 3.4/4.3: BLENDER-v304; 5.x: BLENDER17-01v0502
    m = re.match(rb"BLENDER[-_]?(?:\d\d-\d\d)?v(\d{3,4})", bytes(data[:24]))
    assert m, bytes(data[:24])
    digits = len(m.group(1))
    data[m.start(1):m.end(1)] = b"999".rjust(digits, b"0")  # as Blender 9.99 saved it
    open(src, "wb").write(data)
    refused(tmp_path, "bake", src, "-o", out, match=f"{src}: saved by Blender 9.99, newer than this Blender")
    status, text = run_cli("bake", src, "-o", out, "--allow-downgrade", "--objects", "good")
    assert f"note: {src} was saved by Blender 9.99, newer than this Blender" in text and os.path.exists(out)
    status, text = run_cli("compare", src, "--objects", "good")  # compare writes nothing: a note alone
    assert "it may not have read all of it" in text
