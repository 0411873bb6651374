#!/usr/bin/env bash
# tests/gui/run.sh BLENDER OUT.png: Blender's UI under Xvfb drawing the rotblend panels; fails on any
# Python traceback in its output (draw errors are printed, not raised). Input comes from the test alone
# (window.event_simulate: Esc stopping a bake).
set -uo pipefail
log="$(mktemp)"
trap 'rm -f "$log" "$log.clean"' EXIT
timeout 300 xvfb-run -a -s "-screen 0 1600x1000x24" env PATH="/usr/bin:$PATH" "$1" --factory-startup \
  --enable-event-simulate --python-exit-code 1 --python "$(dirname "$0")/panels.py" -- "$2" >"$log" 2>&1
status=$?
cat "$log"
# Blender's own start-up error where Debian's 5.2 lacks a module (bl_pkg, cattrs) is no draw error
python3 "$(dirname "$0")/../blender_noise.py" <"$log" >"$log.clean"
if [ $status -ne 0 ] || grep -q "Traceback" "$log.clean" || ! grep -q "PANELS DRAWN" "$log" || [ ! -s "$2" ]; then
  echo "FAILED: Blender's UI did not draw the rotblend panels cleanly (exit $status)"
  exit 1
fi
echo "the rotblend panels drew without error: $2"
