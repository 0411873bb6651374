"""A batch's inputs, outputs and command lines (addon/batch.py), with no Blender: what it hands each
worker is the single-file command line with the batch's options."""
import os
import sys

import pytest

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from addon import batch, cli  # noqa: E402  the source tree's, no bpy needed


def touch(path):
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text("")
    return str(path)


def test_inputs_mirror_their_names_each_file_once(tmp_path):
    lib = tmp_path / "lib"
    a, b = touch(lib / "a.bvh"), touch(lib / "deep" / "b.GLB")
    touch(lib / "notes.txt")
    touch(lib / ".hidden.bvh")
    c = touch(tmp_path / "c.blend")
    got = batch.inputs_of([str(lib), c, a, str(tmp_path / "*.blend")])
    assert got == [(a, "a.blend"), (b, os.path.join("deep", "b.blend")), (c, "c.blend")]


def test_inputs_that_name_nothing_or_share_an_output_are_refused(tmp_path):
    touch(tmp_path / "x" / "a.bvh")
    touch(tmp_path / "y" / "a.glb")
    with pytest.raises(batch.BatchError, match="would both be baked into a.blend"):
        batch.inputs_of([str(tmp_path / "x"), str(tmp_path / "y")])
    with pytest.raises(batch.BatchError, match="no .blend, .bvh, .glb or .gltf file there"):
        batch.inputs_of([str(tmp_path / "*.gltf")])
    (tmp_path / "empty").mkdir()
    with pytest.raises(batch.BatchError, match="no .blend"):
        batch.inputs_of([str(tmp_path / "empty")])


def test_a_batch_is_more_than_one_input_a_folder_a_glob_or_an_output_with_a_slash(tmp_path):
    f = touch(tmp_path / "a.bvh")
    assert not batch.wanted(["bake", f, "-o", str(tmp_path / "a.blend")])
    assert batch.wanted(["bake", f, "-o", str(tmp_path / "out") + "/"])
    assert not batch.wanted(["bake", f, "-o", str(tmp_path)])  # a folder with no slash: the single bake refuses it
    assert batch.wanted(["bake", str(tmp_path), "-o", "x.blend"])
    assert batch.wanted(["bake", str(tmp_path / "*.bvh"), "-o", "x.blend"])
    assert batch.wanted(["bake", f, f, "-o", "x.blend"])
    assert not batch.wanted(["bake", "-o", "x.blend"])  # no input: the single bake says why


def test_each_file_gets_the_batchs_options_as_given():
    argv = ["lib/", "-o", "out/", "--jobs", "3", "--resume", "--scheme", "squad", "--step", "0.5",
            "--bones", "arm\\,L,leg", "--bones", "head", "--ghost", "--bvh-rotate-mode", "QUATERNION",
            "--frame-start", "10"]
    p = batch.parser("bake")
    args = p.parse_args(argv)
    one = batch.file_argv("bake", args, p, "lib/a.bvh", "out/a.blend")
    assert one[:4] == ["bake", "lib/a.bvh", "-o", "out/a.blend"]
    single = cli.parser().parse_args(one)
    for name in ("scheme", "step", "bones", "ghost", "bvh_rotate_mode", "frame_start", "method", "tolerance"):
        assert getattr(single, name) == getattr(args, name), name
    assert "--jobs" not in one and "--resume" not in one
    # --bvh-rotate-mode only where the file is a .bvh
    glb = batch.file_argv("bake", args, p, "lib/b.glb", "out/b.blend")
    assert "--bvh-rotate-mode" not in glb and cli.parser().parse_args(glb).scheme == "squad"


def test_a_compare_batch_writes_each_files_report():
    p = batch.parser("compare")
    args = p.parse_args(["lib/", "-o", "out/", "--step", "0.25"])
    one = batch.file_argv("compare", args, p, "lib/a.bvh", "out/a.json")
    assert one == ["compare", "lib/a.bvh", "--report", "out/a.json", "--step", "0.25"]
    assert cli.parser().parse_args(one).report == "out/a.json"
    with pytest.raises(SystemExit):  # a bake's own options are no compare's
        batch.parser("compare").parse_args(["lib/", "-o", "out/", "--ghost"])
