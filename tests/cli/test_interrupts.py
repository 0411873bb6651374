"""Interruptions and full disks, as a pipeline meets them: Ctrl-C (SIGINT to the terminal's process
group) or SIGTERM to the command while Blender starts or during the save stops it with exit 128 + the
signal and one line, and leaves nothing behind: no output, no hidden partial file."""
import os
import shutil
import signal
import subprocess
import tempfile
import time

import pytest
from conftest import DATA, ENV, ROOT, run_cli
from blender_noise import without_blender_noise

BVH = os.path.join(DATA, "cmu_131_01.bvh")
SLOW = ("--step", "0.1")  # a bake with keys every 0.1 frame: a save long enough to be caught in the act


def start(tmp_path):
    """The command baking into tmp_path, in a session of its own (its process group: a terminal's)."""
    return subprocess.Popen([os.path.join(ROOT, "scripts", "rotblend"), "bake", BVH, "-o", str(tmp_path / "out.blend"),
                             "--report", str(tmp_path / "r.json"), *SLOW], env=ENV, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)


def saving(tmp_path, p):
    """Waits until the save has begun (its hidden partial file is there); False where the run ended first."""
    while p.poll() is None:
        if any(".part.blend" in n for n in os.listdir(tmp_path)):
            return True
        time.sleep(0.002)
    return False


@pytest.mark.parametrize("how", ["ctrl-c", "sigterm"])
@pytest.mark.parametrize("when", ["starting", "saving"])
def test_an_interrupted_bake_exits_with_the_signal_and_leaves_nothing(tmp_path, how, when):
    p = start(tmp_path)
    if when == "saving":
        assert saving(tmp_path, p), p.communicate()[0]
    else:
        time.sleep(0.3)  # Blender is starting: before the command line has set its handlers
        assert p.poll() is None
    if how == "ctrl-c":
        os.killpg(p.pid, signal.SIGINT)  # as a terminal sends it: to every process of the group
    else:
        p.send_signal(signal.SIGTERM)  # to the command alone, as a scheduler or timeout(1) sends it
    out = without_blender_noise(p.communicate(timeout=300)[0])
    status = 130 if how == "ctrl-c" else 143
    name = "SIGINT" if how == "ctrl-c" else "SIGTERM"
    assert p.returncode == status, out
    assert out.strip().splitlines()[-1] == f"rotblend: interrupted by {name}: nothing written", out
    assert os.listdir(tmp_path) == [], out


@pytest.mark.skipif(os.geteuid() != 0 or not shutil.which("mount"), reason="mounting a small tmpfs needs root")
def test_a_full_disk_is_said_to_be_full():
    with tempfile.TemporaryDirectory() as folder:
        if subprocess.run(["mount", "-t", "tmpfs", "-o", "size=256k", "tmpfs", folder]).returncode != 0:
            pytest.skip("no tmpfs here")
        try:
            status, text = run_cli("bake", BVH, "-o", os.path.join(folder, "out.blend"), check=False)
            lines = text.strip().splitlines()
            assert status == 2 and lines[0].startswith(f"rotblend: error: {folder}/out.blend: the disk holding "
                                                       f"{folder} is full ("), text
            assert lines[0].endswith("; nothing written") and os.listdir(folder) == []
            # Blender 5.2 prints the failed save's report again as it quits: that alone may follow
            said = lines[0].split("Blender says: ")[1].split(");")[0]
            assert all(line == f"Error: {said}" for line in lines[1:]), text
            status, text = run_cli("bake", BVH, "-o", os.path.join(folder, "out.blend"), "--report",
                                   os.path.join(folder, "r.json"), "--bones", "Hips", "--objects", "cmu_131_01",
                                   check=False)
            assert status == 2 and "is full" in text and os.listdir(folder) == [], text
        finally:
            subprocess.run(["umount", folder])
