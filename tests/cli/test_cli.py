"""The rotblend command line on real data: the CMU motion-capture clip and the Khronos Fox."""
import json
import os

import struct

import pytest
from conftest import run_blender, run_cli


def test_cmu_bvh_bakes_and_interpolating_scheme_keeps_every_key(tmp_path, data):
    # keys on every frame, a step of 1: no segment has a sample inside, nothing to write, and it says so
    out, report = str(tmp_path / "cmu.blend"), str(tmp_path / "cmu.json")
    status, text = run_cli("bake", os.path.join(data, "cmu_131_01.bvh"), "-o", out, "--report", report)
    r = json.load(open(report))
    assert r["totals"]["keys_written"] == 0 and "31 of 31 targets have nothing to mend" in text
    # a step of 0.5: each frame baked between its keys
    status, text = run_cli("bake", os.path.join(data, "cmu_131_01.bvh"), "-o", out, "--report", report,
                           "--step", "0.5")
    assert "baked 31 targets" in text
    r = json.load(open(report))
    assert r["totals"]["targets"] == 31
    # keys counted in one unit, F-curve points: 994 frames of three Euler channels read
    assert all(t["key_frames"] == 994 and t["keys_read"] == 3 * 994 and t["samples"] == 1987 for t in r["targets"])
    assert r["totals"]["keys_read"] == 31 * 3 * 994
    assert f"{31 * 3 * 994:,} keys read, {r['totals']['keys_written']:,} keys written" in text
    # channels the bake had nothing to change in (end bones that never move) are not rewritten; those it
    # rewrites play the rebake at every 1/16 frame
    written = [t for t in r["targets"] if t["written_channels"]]
    assert written and all(t["keys_written"] > 0 and t["subframe"]["max_angle_deg"] < 0.01 for t in written)
    assert r["totals"]["subframe"]["max_angle_deg"] < 0.01 and "at every 1/16 frame" in text
    assert {t["rotation_mode"] for t in r["targets"]} <= {"ZYX", "ZXY"}
    assert r["options"]["method"] == "geodesic" and r["options"]["scheme"] == "catmull_rom"
    facts = run_blender("blend_facts.py", "400", blend=out)
    assert facts["actions"]["cmu_131_01"]["fake_user"]  # the original is kept
    ob = facts["objects"]["cmu_131_01"]
    assert ob["action"] == "cmu_131_01.rotblend" and ob["original"] == "cmu_131_01"
    # an interpolating scheme: the baked rig shows the original at every key
    assert max(ob["worst_angle_to_original"].values()) < 1e-5


def test_cmu_as_quaternions_comes_out_sign_continuous(tmp_path, data):
    out = str(tmp_path / "q.blend")
    run_cli("bake", os.path.join(data, "cmu_131_01.bvh"), "-o", out, "--bvh-rotate-mode", "QUATERNION",
            "--scheme", "linear", "--bones", "Hips,LeftHip,LeftKnee,Chest")
    facts = run_blender("blend_facts.py", "994", blend=out)
    ob = facts["objects"]["cmu_131_01"]
    baked = ("Hips", "LeftHip", "LeftKnee", "Chest")
    flips = ob["raw_quaternion_sign_flips"]
    assert sum(flips["original"].values()) > 0  # the importer leaves flips (long-way spins) in this clip
    assert all(flips["baked"][b] == 0 for b in baked)
    assert set(ob["worst_angle_to_original"]) >= {"Hips", "LeftHip", "LeftKnee", "Chest"}
    assert max(ob["worst_angle_to_original"][b] for b in ("Hips", "LeftHip", "LeftKnee", "Chest")) < 1e-5


def test_fox_glb_bakes_its_quaternion_keys(tmp_path, data):
    out, report = str(tmp_path / "fox.blend"), str(tmp_path / "fox.json")
    run_cli("bake", os.path.join(data, "Fox.glb"), "-o", out, "--report", report, "--step", "0.5")
    r = json.load(open(report))
    bones = [t for t in r["targets"] if t["bone"]]
    assert len(bones) >= 20 and all(t["rotation_mode"] == "QUATERNION" for t in bones)
    # every segment is either kept as keyed or rebaked, and a rebaked one has a key on every sample
    assert all(sum(t["segments"][k] for k in ("kept", "rebaked_linear", "rebaked_curve")) == t["key_frames"] - 1
               for t in bones)
    # a key at each sample, and keys between only where a half frame turns too far for Blender's chord
    assert all(t["keys_written"] <= 4 * 1.5 * t["samples"] for t in bones)
    assert r["totals"]["subframe"]["max_angle_deg"] < 0.01
    assert sum(t["segments"]["rebaked_linear"] for t in bones) > 0
    facts = run_blender("blend_facts.py", "400", blend=out)
    fox = [o for o in facts["objects"].values() if o["original"]]
    assert fox and sum(fox[0]["raw_quaternion_sign_flips"]["baked"].values()) == 0


def test_the_c2_scheme_bakes_from_the_command_line(tmp_path, data):
    out, report = str(tmp_path / "c2.blend"), str(tmp_path / "c2.json")
    run_cli("bake", os.path.join(data, "cmu_131_01.bvh"), "-o", out, "--report", report, "--bones", "Hips,LeftKnee",
            "--rekey", "8", "--scheme", "c2", "--bvh-rotate-mode", "QUATERNION")
    r = json.load(open(report))
    assert r["options"]["scheme"] == "c2" and len(r["targets"]) == 2
    for t in r["targets"]:  # through every key it kept
        assert t["compare"]["key_fidelity_rebaked_max_deg"] < 1e-6 and t["keys_written"] > 0


def test_refusals_exit_non_zero_with_one_line(tmp_path, data):
    bvh = os.path.join(data, "cmu_131_01.bvh")
    status, text = run_cli("bake", bvh, "-o", str(tmp_path / "x.blend"), "--objects", "Nope", check=False)
    assert status == 2 and "rotblend: error: no object named 'Nope' in the scene" in text
    assert not (tmp_path / "x.blend").exists()
    status, text = run_cli("bake", bvh, "-o", str(tmp_path / "x.blend"), "--bones", "NoSuchBone", check=False)
    assert status == 2 and "no bone named 'NoSuchBone'" in text
    status, text = run_cli("bake", str(tmp_path / "missing.bvh"), "-o", str(tmp_path / "x.blend"), check=False)
    assert status == 2 and "missing.bvh: no such file" in text
    status, text = run_cli("bake", bvh, "-o", str(tmp_path / "x.blend"), "--method", "euler", "--scheme", "squad",
                           check=False)
    assert status == 2 and "'squad' works only with method 'geodesic'" in text
    status, text = run_cli("bake", bvh, "-o", str(tmp_path / "x.blend"), "--step", "0", check=False)
    assert status == 2 and "step: must be 0.02 frames or more" in text


def test_cmu_smoothed_on_its_rotations_into_a_few_keys(tmp_path, data):
    bvh, out, report = os.path.join(data, "cmu_131_01.bvh"), str(tmp_path / "s.blend"), str(tmp_path / "s.json")
    status, text = run_cli("bake", bvh, "-o", out, "--report", report, "--smooth", "6", "--tolerance", "0.2")
    r = json.load(open(report))
    assert r["options"]["smooth"] == 6.0 and "smoothed 31" in text
    moving = [t for t in r["targets"] if t["smoothed"]["max_deg"] > 0]
    assert len(moving) >= 20  # the joints that never move are left as they are
    assert all(t["smoothed"]["jitter_rebaked"] < t["smoothed"]["jitter_blender"] for t in moving)
    assert r["totals"]["fit"]["keys"] < 0.5 * r["totals"]["fit"]["keys_every_step"]
    assert r["totals"]["fit"]["max_angle_deg"] <= 0.2  # read back from Blender at every 1/16 frame
    # at the clip's 120 fps its Nyquist frequency is 60 Hz: one line, exit 2, nothing written
    for args, message in ((["--smooth", "70"], "at or above the Nyquist frequency, 60"),
                          (["--smooth", "6", "--smooth-sigma", "2"], "not both"),
                          (["--smooth-order", "5"], "invalid choice")):
        status, text = run_cli("bake", bvh, "-o", str(tmp_path / "x.blend"), *args, check=False)
        assert status == 2 and message in text and len(text.strip().splitlines()) == 1, text
        assert not (tmp_path / "x.blend").exists()


def png_size(path):
    with open(path, "rb") as f:
        head = f.read(24)
    assert head[:8] == b"\x89PNG\r\n\x1a\n" and head[12:16] == b"IHDR"
    return struct.unpack(">II", head[16:24])


@pytest.mark.parametrize("name,extra", [("cmu_131_01.bvh", ["--bvh-rotate-mode", "QUATERNION", "--rekey", "8"]),
                                        ("Fox.glb", ["--step", "0.25"])])
def test_compare_on_real_data_checked_with_mathutils(tmp_path, data, name, extra):
    report, png = str(tmp_path / "r.json"), str(tmp_path / "p.png")
    status, text = run_cli("compare", os.path.join(data, name), "--method", "geodesic", "--scheme", "linear",
                           "--report", report, "--plot", png, *extra)
    r = json.load(open(report))
    assert png_size(png) == (r["plot"]["width"], r["plot"]["height"]) and len(r["plot"]["targets"]) == 3
    assert r["plot"]["targets"] == [t["target"] for t in r["targets"][:3]]  # the worst three
    devs = [t["compare"]["max_deviation_deg"] for t in r["targets"]]
    assert devs == sorted(devs, reverse=True) and devs[0] > 0
    assert r["targets"][0]["target"] in text  # the printed table starts with the worst
    for t in r["targets"]:
        # slerp: constant speed in every LINEAR segment rebaked; those kept as they are (Blender already
        # plays them at constant speed on the arc, or keys a frame apart leave nothing between to bake)
        # play as Blender plays them
        ratios, kept = t["series"]["linear_speed_ratio_rebaked"], t["series"]["segment_kept"]
        assert all(x is None or x == pytest.approx(1.0, abs=1e-4) for x, k in zip(ratios, kept) if not k)
        # per point: the samples, and 1/16 frame apart between them where a bake would write
        assert len(t["series"]["deviation_deg"]) == len(t["series"]["frames"]) == t["points"] >= t["samples"]
    facts = run_blender("compare_facts.py", os.path.join(data, name), report,
                        extra[1] if extra[0] == "--bvh-rotate-mode" else "-", extra[3] if "--rekey" in extra else "0")
    for t, f in zip(r["targets"], facts):
        assert t["compare"]["long_way_segments"] == f["long_way"], t["target"]
        assert t["compare"]["min_norm"] == pytest.approx(f["min_norm"], abs=1e-5), t["target"]
        assert t["compare"]["max_deviation_deg"] == pytest.approx(f["deviation_at_max"], abs=2e-3), t["target"]
    if name.startswith("cmu"):
        assert sum(t["compare"]["long_way_segments"] for t in r["targets"]) > 0  # the importer's sign flips
        # --rekey 8: both curves against the dropped original frames, the ground truth; at the keys kept
        # (every 8th, and the last) both are the truth itself
        for t in r["targets"]:
            g = t["ground_truth"]
            assert len(g["frames"]) == len(g["blender_deg"]) == len(g["rebaked_deg"]) > 8
            kept = [n for n, f in enumerate(g["frames"]) if n % 8 == 0]
            assert max(g["blender_deg"][n] for n in kept) < 1e-3 and max(g["rebaked_deg"][n] for n in kept) < 1e-3
            assert g["blender_max_deg"] == pytest.approx(max(g["blender_deg"]), abs=1e-5)
        assert max(t["ground_truth"]["blender_max_deg"] for t in r["targets"]) > 1  # thinning loses motion


def test_compare_default_options_on_the_fox_read_at_a_glance(tmp_path, data):
    png = str(tmp_path / "fox.png")
    status, text = run_cli("compare", os.path.join(data, "Fox.glb"), "--plot", png, "--plot-targets", "2")
    assert png_size(png) == (1200, 520)
    # a .glb's every animation: the Fox's Survey, Walk and Run, 20 bones each (Run's keys fall between frames)
    assert "note: 40 of 60 targets have a key on every sampled frame" in text


def test_a_default_bake_keeps_what_the_animator_meant(tmp_path):
    # the intent issue's scene, baked by the command line with its defaults, then played back
    scene, out, report = str(tmp_path / "intent.blend"), str(tmp_path / "baked.blend"), str(tmp_path / "r.json")
    run_blender("intent_scene.py", scene)
    run_cli("bake", scene, "-o", out, "--report", report)
    f = run_blender("intent_facts.py", blend=out)
    for name in ("wheel", "prop", "steps", "sine", "back", "handles"):  # Blender already plays them right
        assert f[name]["max_deg"] < 0.01, (name, f[name])
    assert f["hold"]["hold_drift_deg"] < 0.01
    assert f["linear"]["off_slerp_deg"] < 0.01  # LINEAR keys: constant-speed great arcs
    flip = f["flip"]
    assert flip["turned_before_deg"] > 250 and flip["turned_after_deg"] < 1.05 * flip["short_deg"]
    cycle = f["cycle"]
    assert cycle["second_period_deg"] < 0.01 and cycle["seam_step_ratio"] < 1.5 and cycle["modifiers"] == ["CYCLES"]
    r = json.load(open(report))
    t = {x["target"]: x for x in r["targets"]}
    assert t["hold"]["segments"]["kept"] == 1 and t["wheel"]["segments"]["kept"] == 1
    assert t["flip"]["compare"]["long_way_segments"] == 2 and t["hold"]["compare"]["hold_drift_rebaked_deg"] < 0.01
    assert {"max_corner_blender", "max_corner_rebaked", "linear_speed_ratio_rebaked"} <= set(t["linear"]["compare"])
