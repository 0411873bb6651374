import json
import os
import subprocess
import sys

import pytest

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.abspath(os.path.join(HERE, "..", ".."))
ADDON_DIR = os.environ.get("ROTBLEND_ADDON_DIR", os.path.join(ROOT, "build", "addon"))
DATA = os.path.join(ROOT, "tests", "data")
sys.path.insert(0, os.path.join(ROOT, "tests"))
from blender_noise import without_blender_noise  # noqa: E402

ENV = dict(os.environ, PATH="/usr/bin:" + os.environ.get("PATH", ""), ROTBLEND_ADDON_DIR=ADDON_DIR)
BLENDER = os.environ.get("ROTBLEND_BLENDER", "blender")  # scripts/rotblend's too; official.sh sets a bpy one


def run_cli(*args, check=True):
    """scripts/rotblend with these arguments: (exit status, output, Blender's own start-up noise left out)."""
    p = subprocess.run([os.path.join(ROOT, "scripts", "rotblend"), *args], env=ENV, capture_output=True, text=True,
                       timeout=600)
    if check and p.returncode != 0:
        raise AssertionError(f"rotblend {' '.join(args)} exited {p.returncode}:\n{p.stdout}\n{p.stderr}")
    return p.returncode, without_blender_noise(p.stdout + p.stderr)


def run_blender(script, *args, env=None, blend=None):
    """Runs tests/cli/<script> in a fresh headless Blender; returns the JSON it prints after 'RESULT '."""
    cmd = [BLENDER, "-b", "--factory-startup"] + ([blend] if blend else []) + [
        "--python-exit-code", "1", "--python", os.path.join(HERE, script), "--", *args]
    p = subprocess.run(cmd, env=dict(ENV, **(env or {})), capture_output=True, text=True, timeout=600)
    lines = [s for s in p.stdout.splitlines() if s.startswith("RESULT ")]
    if p.returncode != 0 or not lines:
        raise AssertionError(f"{script} exited {p.returncode}:\n{p.stdout[-4000:]}\n{p.stderr[-4000:]}")
    return json.loads(lines[-1][len("RESULT "):])


@pytest.fixture
def data():
    return DATA


sys.path.insert(0, HERE)
