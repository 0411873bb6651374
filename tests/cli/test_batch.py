"""`rotblend bake IN... -o OUTDIR/`: many files in one call through a few long-lived Blenders
(rotblend_addon/batch.py). Each test runs scripts/rotblend, real Blender workers and real files: a
short clip of the CMU capture, a still one (nothing to bake), an empty and a truncated file."""
import json
import os
import re
import signal
import subprocess
import time

import pytest

from conftest import DATA, ENV, ROOT, run_cli

ROTBLEND = os.path.join(ROOT, "scripts", "rotblend")


def clip(path, frames, start=0):
    """The CMU capture's first `frames` frames from `start` on, as a BVH file."""
    src = open(os.path.join(DATA, "cmu_131_01.bvh")).read().splitlines()
    i = src.index("MOTION")
    body = src[i + 3 + start:i + 3 + start + frames]
    with open(path, "w") as f:
        f.write("\n".join(src[:i + 1] + [f"Frames: {len(body)}", src[i + 2]] + body) + "\n")


@pytest.fixture
def library(tmp_path):
    """A folder of inputs: two clips (one in a sub-folder), one still, an empty and a truncated file, and
    a text file that is no input."""
    lib = tmp_path / "lib"
    (lib / "walks").mkdir(parents=True)
    clip(lib / "a.bvh", 30)
    clip(lib / "walks" / "b.bvh", 30, start=200)
    clip(lib / "still.bvh", 1)
    (lib / "empty.bvh").write_text("")
    (lib / "cut.bvh").write_text(open(os.path.join(DATA, "cmu_131_01.bvh")).read()[:3000])
    (lib / "README.txt").write_text("not an input")
    return lib


def summary(outdir, base):
    """OUTDIR/summary.json's records by their input's path under base."""
    with open(os.path.join(outdir, "summary.json")) as f:
        return {os.path.relpath(r["input"], base): r for r in json.load(f)["files"]}


def test_a_batch_bakes_every_file_and_a_bad_one_fails_alone(library, tmp_path):
    out = tmp_path / "out"
    status, said = run_cli("bake", str(library), "-o", f"{out}/", "--step", "0.5", "--jobs", "2", check=False)
    assert status == 1, said  # some failed
    recs = summary(out, library)
    assert set(recs) == {"a.bvh", "walks/b.bvh", "still.bvh", "empty.bvh", "cut.bvh"}  # README.txt is no input
    for name in ("a.bvh", "walks/b.bvh"):
        r = recs[name]
        assert r["status"] == "baked" and r["attempts"] == 1 and r["reason"] is None
        assert r["keys_read"] > 0 and r["keys_written"] > 0 and 0 <= r["worst_subframe_deg"] < 0.01
        assert os.path.isfile(r["output"])
    assert recs["walks/b.bvh"]["output"] == str(out / "walks" / "b.blend")  # a folder's files keep their place
    assert "Nothing to bake" in recs["still.bvh"]["reason"]
    assert "cannot be read" in recs["empty.bvh"]["reason"] and "cannot be read" in recs["cut.bvh"]["reason"]
    for name in ("still.bvh", "empty.bvh", "cut.bvh"):
        assert recs[name]["status"] == "failed" and "\n" not in recs[name]["reason"]
        assert not os.path.exists(recs[name]["output"])
    assert sorted(os.listdir(out)) == ["a.blend", "summary.json", "walks"]  # nothing half written
    assert f"failed: {library / 'empty.bvh'}" in said
    # a file baked in a batch is baked as it is alone
    _, alone = run_cli("bake", str(library / "a.bvh"), "-o", str(tmp_path / "alone.blend"), "--step", "0.5")
    written = re.search(r"([\d,]+) keys written", alone).group(1).replace(",", "")
    assert recs["a.bvh"]["keys_written"] == int(written)


def test_resume_leaves_what_was_baked_and_bakes_what_changed(library, tmp_path):
    out = tmp_path / "out"
    run_cli("bake", str(library / "a.bvh"), str(library / "walks" / "b.bvh"), str(library / "empty.bvh"),
            "-o", f"{out}/", check=False)
    first = summary(out, library)
    made = {n: os.path.getmtime(first[n]["output"]) for n in ("a.bvh", "walks/b.bvh")}
    time.sleep(0.05)
    os.utime(library / "walks" / "b.bvh")  # changed since: newer than its output
    status, said = run_cli("bake", str(library / "a.bvh"), str(library / "walks" / "b.bvh"),
                           str(library / "empty.bvh"), "-o", f"{out}/", "--resume", check=False)
    assert status == 1, said
    again = summary(out, library)
    assert again["a.bvh"]["status"] == "skipped" and again["a.bvh"]["keys_written"] == first["a.bvh"]["keys_written"]
    assert os.path.getmtime(again["a.bvh"]["output"]) == made["a.bvh"]  # not written again
    b = again["walks/b.bvh"]
    assert b["status"] == "baked" and os.path.getmtime(b["output"]) > made["walks/b.bvh"]
    assert again["empty.bvh"]["status"] == "failed"  # a failure is tried again
    assert "1 baked, 1 skipped (--resume), 1 failed of 3 files" in said


def workers(parent):
    """The pids of the Blender workers process `parent` started: its children running cli.serve."""
    p = subprocess.run(["pgrep", "-P", str(parent), "-f", "cli.serve"], capture_output=True, text=True)
    return {int(x) for x in p.stdout.split()}


def cluster_blenders(cluster):
    """The pids of the Blenders a batch started on a Dask cluster's workers (none where no cluster)."""
    pids = [n.process.pid for n in cluster.workers.values()] if cluster else []
    return {b for pid in pids if pid for b in workers(pid)}


def start(*args):
    return subprocess.Popen([ROTBLEND, "bake", *args], env=ENV, stdout=subprocess.PIPE, stderr=subprocess.STDOUT,
                            text=True)


def kill_workers(batch, count, timeout=120):
    """Kills the first `count` workers of a batch, each as soon as it runs (with its file handed to it)."""
    killed, t0 = set(), time.monotonic()
    while len(killed) < count and time.monotonic() - t0 < timeout:
        for pid in workers(batch.pid) - killed:
            os.kill(pid, signal.SIGKILL)
            killed.add(pid)
        time.sleep(0.02)
    return killed


def test_a_killed_worker_is_replaced_and_its_file_tried_once_more(library, tmp_path):
    out = tmp_path / "out"
    p = start(str(library / "a.bvh"), "-o", f"{out}/", "--jobs", "1")
    assert len(kill_workers(p, 1)) == 1
    said = p.communicate(timeout=300)[0]
    assert p.returncode == 0, said
    r = summary(out, library)["a.bvh"]
    assert r["status"] == "baked" and r["attempts"] == 2
    # killed twice: the file is failed, the next one baked by a new worker
    out2 = tmp_path / "out2"
    p = start(str(library / "a.bvh"), str(library / "walks" / "b.bvh"), "-o", f"{out2}/", "--jobs", "1")
    assert len(kill_workers(p, 2)) == 2
    said = p.communicate(timeout=300)[0]
    assert p.returncode == 1, said
    recs = summary(out2, library)
    assert recs["a.bvh"]["status"] == "failed" and recs["a.bvh"]["attempts"] == 2
    assert recs["a.bvh"]["reason"] == "worker lost twice: its Blender was killed by SIGKILL"
    assert recs["walks/b.bvh"]["status"] == "baked"
    assert sorted(os.listdir(out2)) == ["b.blend", "summary.json"]  # no temporary file of a.blend left


@pytest.mark.parametrize("where", ["here", "dask"])
def test_ctrl_c_stops_the_batch_keeps_what_is_done_and_writes_the_summary(library, tmp_path, where, request):
    out = tmp_path / "out"
    many = []
    for n in range(6):
        clip(tmp_path / f"c{n}.bvh", 120, start=10 * n)
        many.append(str(tmp_path / f"c{n}.bvh"))
    cluster = request.getfixturevalue("dask_cluster") if where == "dask" else None
    on = ["--scheduler", cluster.scheduler_address] if cluster else ["--jobs", "1"]
    p = start(*many, "-o", f"{out}/", "--step", "0.25", *on)
    t0, seen = time.monotonic(), set()
    while time.monotonic() - t0 < 120:  # once the first file is done
        seen |= workers(p.pid) | cluster_blenders(cluster)
        try:
            if json.load(open(out / "summary.json"))["files"]:
                break
        except (OSError, ValueError):
            pass
        time.sleep(0.05)
    seen |= workers(p.pid) | cluster_blenders(cluster)
    assert seen
    p.send_signal(signal.SIGINT)
    said = p.communicate(timeout=120)[0]
    assert p.returncode == 130, said
    assert "stopped by SIGINT" in said
    recs = summary(out, tmp_path)
    baked = [n for n, r in recs.items() if r["status"] == "baked"]
    assert baked and len(baked) < 6 and len(recs) == 6
    assert all(r["status"] == "interrupted" for n, r in recs.items() if n not in baked)
    assert sorted(os.listdir(out)) == sorted([n.replace(".bvh", ".blend") for n in baked] + ["summary.json"])
    for pid in seen:  # every worker ended
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)


@pytest.mark.parametrize("args, why", [
    (["{lib}/", "-o", "{out}/", "--jobs", "0"], "--jobs must be 1 or more"),
    (["{lib}/", "-o", "{out}/", "--report", "r.json"], "--report: a batch writes OUTDIR/summary.json"),
    (["{lib}/", "-o", "{out}/", "--step", "-1"], "step"),
    (["{lib}/walks/*.glb", "-o", "{out}/"], "no .blend, .bvh, .glb or .gltf file there"),
    (["{lib}/a.bvh", "{lib}/walks/a.bvh", "-o", "{out}/"], "would both be baked into a.blend"),
    (["{lib}/a.bvh", "{lib}/walks/b.bvh", "-o", "{out}.blend"], "a batch writes into a folder"),
])
def test_a_batch_that_cannot_start_says_why_and_writes_nothing(library, tmp_path, args, why):
    clip(library / "walks" / "a.bvh", 5)
    out = tmp_path / "out"
    status, said = run_cli("bake", *[a.format(lib=library, out=out) for a in args], check=False)
    assert status == 2 and why in said and said.count("\n") <= 1, said
    assert not out.exists() and not os.path.exists(f"{out}.blend")


def test_a_file_past_the_timeout_fails_and_its_worker_is_replaced(library, tmp_path):
    # a timeout shorter than a Blender's start-up: each attempt passes it, and a new worker is started
    out = tmp_path / "out"
    status, said = run_cli("bake", str(library / "a.bvh"), "-o", f"{out}/", "--timeout", "0.2", check=False)
    assert status == 1, said
    r = summary(out, library)["a.bvh"]
    assert r["status"] == "failed" and r["attempts"] == 2
    assert r["reason"] == "worker lost twice: no result in 0.2 s: its Blender was stopped"
    assert sorted(os.listdir(out)) == ["summary.json"]


@pytest.fixture(scope="module")
def dask_cluster():
    """A real Dask scheduler and two workers on 127.0.0.1, one thread each."""
    distributed = pytest.importorskip("distributed", reason="python3-distributed (scripts/bootstrap.sh installs it)")
    with distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                                  dashboard_address=None) as cluster:
        yield cluster


def test_a_batch_on_a_dask_cluster_gives_what_the_local_pool_gives(library, tmp_path, dask_cluster):
    local, on_dask = tmp_path / "local", tmp_path / "dask"
    run_cli("bake", str(library), "-o", f"{local}/", "--step", "0.5", check=False)
    status, said = run_cli("bake", str(library), "-o", f"{on_dask}/", "--step", "0.5", "--scheduler",
                           dask_cluster.scheduler_address, check=False)
    assert status == 1, said
    a, b = summary(local, library), summary(on_dask, library)
    assert set(a) == set(b)
    for name in a:
        for key in ("status", "reason", "keys_read", "keys_written", "worst_subframe_deg"):
            assert b[name][key] == a[name][key], (name, key)
    assert os.path.isfile(on_dask / "walks" / "b.blend")
    # and --resume there too: what was baked is left
    status, said = run_cli("bake", str(library), "-o", f"{on_dask}/", "--resume", "--step", "0.5",
                           "--scheduler", dask_cluster.scheduler_address, check=False)
    assert "2 baked" not in said and "2 skipped (--resume), 3 failed of 5 files" in said, said


def test_a_dask_cluster_whose_hosts_lack_blender_or_no_scheduler_is_said_before_any_task(library, tmp_path,
                                                                                       dask_cluster):
    out = tmp_path / "out"
    p = subprocess.run([ROTBLEND, "bake", str(library / "a.bvh"), "-o", f"{out}/", "--scheduler",
                        dask_cluster.scheduler_address],
                       env=dict(ENV, ROTBLEND_BLENDER="/nonexistent/blender"), capture_output=True, text=True,
                       timeout=120)
    assert p.returncode == 2, p.stdout + p.stderr
    assert "each Dask worker host needs Blender and the add-on" in p.stderr
    assert "no Blender (/nonexistent/blender)" in p.stderr
    assert not (out / "summary.json").exists()
    status, said = run_cli("bake", str(library / "a.bvh"), "-o", f"{out}/", "--scheduler", "tcp://127.0.0.1:9",
                           check=False)
    assert status == 2 and "no Dask scheduler there" in said, said


def test_a_compare_batch_writes_each_files_report_and_changes_nothing(library, tmp_path):
    out = tmp_path / "out"
    before = {p: p.read_bytes() for p in library.rglob("*.bvh")}
    status, said = run_cli("compare", str(library), "-o", f"{out}/", "--step", "0.5", check=False)
    assert status == 1, said
    recs = summary(out, library)
    assert {n: r["status"] for n, r in recs.items()} == {
        "a.bvh": "compared", "walks/b.bvh": "compared", "still.bvh": "failed", "empty.bvh": "failed",
        "cut.bvh": "failed"}
    for name in ("a.bvh", "walks/b.bvh"):
        r = recs[name]
        with open(r["output"]) as f:
            report = json.load(f)
        worst = max(report["targets"], key=lambda t: t["compare"]["max_deviation_deg"])
        assert r["targets"] == len(report["targets"]) > 0
        assert (r["max_deviation_deg"], r["worst_target"]) == (worst["compare"]["max_deviation_deg"], worst["target"])
    assert recs["walks/b.bvh"]["output"] == str(out / "walks" / "b.json")
    assert "2 compared, 0 skipped (--resume), 3 failed of 5 files" in said
    assert {p: p.read_bytes() for p in library.rglob("*.bvh")} == before
    # the same numbers as a compare of the file alone
    run_cli("compare", str(library / "a.bvh"), "--step", "0.5", "--report", str(tmp_path / "alone.json"))
    with open(tmp_path / "alone.json") as f:
        alone = json.load(f)
    assert max(t["compare"]["max_deviation_deg"] for t in alone["targets"]) == recs["a.bvh"]["max_deviation_deg"]
