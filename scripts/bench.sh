#!/usr/bin/env bash
# The benchmarks: the native module against scipy, and the bake against Blender's own nla.bake.
# Prints medians and ratios measured in the same run; asserts nothing.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh --quiet
export PATH="/usr/bin:$PATH"
echo "== C++ engine (Google Benchmark)"
build/native/rotblend_bench --benchmark_min_time=0.5
echo "== rotblend.resample against scipy"
python3 native/bench/resample_vs_scipy.py
echo "== bake against bpy.ops.nla.bake"
blender -b --factory-startup --python tests/bench/bake_vs_nla.py -- "$@" 2>&1 | grep -vE "^(Blender|Read prefs|Info:|	|Done in|[0-9.]+$)"
echo "== a motion library in one command against a shell loop of single bakes"
python3 tests/bench/batch.py
echo "== a large rig: 300 bones keyed on every frame of 2,000 (open, bake, compare with its plot)"
blender -b --factory-startup --python tests/bench/large_rig.py -- --profile 2>&1 | grep -vE "^(Blender|Read prefs|Info:|	|Done in|[0-9.]+$)"
echo "== smooth at every instant: Blender against the rebake, and the keys' playback between samples"
for timing in keys scheme; do
  blender -b --factory-startup --python tests/bench/smoothness.py -- --timing "$timing" 2>&1 | grep -E "^(\||Blender [0-9])"
done
echo "== smoothing captured motion against Blender's own Butterworth and Gaussian (Blender 4.2+)"
blender -b --factory-startup --python tests/bench/smoothing.py -- 2>&1 | grep -E "^(\||\(|Blender [0-9])"
echo "== editable bakes: keys and error at a tolerance"
blender -b --factory-startup --python tests/bench/fit_keys.py -- 2>&1 | grep -vE "^(Blender|Read prefs|Info:|	|Done in|[0-9.]+$)"
if command -v xvfb-run >/dev/null; then
  echo "== against Blender's own Decimate (Graph Editor, under Xvfb)"
  timeout 900 xvfb-run -a -s "-screen 0 1600x1000x24" blender --factory-startup --python tests/gui/decimate.py 2>&1 |
    grep -E "^(  |[A-Za-z-]+ .*: a key every frame|Traceback|  File|[A-Za-z]+Error)"
fi
