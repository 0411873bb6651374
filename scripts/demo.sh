#!/usr/bin/env bash
# The demo: installs what is missing, builds, and in headless Blender makes a small rig with Blender's
# rotation troubles (large-angle keys, uneven keys, a quaternion sign flip, an Euler bone), compares
# and bakes it. Writes demo-out/demo.blend, demo-out/report.json and demo-out/compare.png.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh --quiet
export PATH="/usr/bin:$PATH"
blender -b --factory-startup --python-exit-code 1 --python scripts/demo.py -- "${1:-demo-out}" 2>&1 |
  grep -vE '^(Blender [0-9].*|Read prefs: .*|Blender quit|Info: Saved .*|Info: Total files .*)$'
