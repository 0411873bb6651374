"""Runs pytest inside Blender: blender -b --factory-startup --python run_pytest.py -- [pytest args].
The add-on is imported from ROTBLEND_ADDON_DIR (the staged build/addon)."""
import os
import sys

here = os.path.dirname(os.path.abspath(__file__))
sys.path[:0] = [os.environ["ROTBLEND_ADDON_DIR"], here]
sys.dont_write_bytecode = True

import pytest  # noqa: E402  Debian's python3-pytest, visible to Debian's Blender

args = sys.argv[sys.argv.index("--") + 1:] if "--" in sys.argv else [here]
sys.exit(pytest.main(["-q", "-p", "no:cacheprovider", "--rootdir", here] + args))
