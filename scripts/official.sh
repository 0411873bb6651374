#!/usr/bin/env bash
# Official Blender builds, as PyPI's bpy (Blender's own build as a Python module), on this system:
#   scripts/official.sh RELEASE_ZIP VERSION...        (e.g. 4.2.23 4.5.18 5.0.1 on Python 3.11)
# Each VERSION gets a venv of this system's python3 with bpy==VERSION, the NumPy that release
# ships and pytest, scipy, hypothesis, kept in ROTBLEND_BPY_DIR (default /var/cache/rotblend-bpy),
# outside the clone, so that a second run downloads nothing. In it: the add-on from RELEASE_ZIP (the
# legacy zip beside it, unpacked) runs the suite's Blender tests (tests/blender: bake, compare, intent,
# keeps, fit, playback), and the extension zip installs through Blender's own extension machinery
# into a fresh user folder and bakes (tests/official/install_and_bake.py). bpy has no blender
# executable: tests/cli and tests/gui run on the Debian Blenders only (scripts/matrix.sh).
# A VERSION whose Python is not this system's, or that PyPI lacks, fails naming it.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
cache="${ROTBLEND_BPY_DIR:-/var/cache/rotblend-bpy}"
zip="$1"
shift
say() { echo "rotblend official: $*" >&2; }
python=/usr/bin/python3
here_py=$($python -c 'import sys; print("%d.%d" % sys.version_info[:2])')
legacy=$(ls "$(dirname "$zip")"/rotblend-*-legacy.zip)
failed=0
for v in "$@"; do
  case "$v" in 4.* | 5.0.*) wants=3.11 numpy="numpy<2" ;; *) wants=3.13 numpy="" ;; esac
  if [ "$wants" != "$here_py" ]; then
    say "bpy $v: needs Python $wants, this system runs $here_py: not run here"; failed=1; continue
  fi
  venv="$cache/bpy-$v"
  if [ ! -f "$venv/.rotblend-ready" ]; then
    say "bpy $v: making $venv (a download of about 400 MB, once)"
    rm -rf "$venv"
    $python -m venv "$venv"
    "$venv/bin/pip" install -q "bpy==$v" ${numpy:+"$numpy"} pytest scipy hypothesis 2>&1 | grep -v "^WARNING: Location" || true
    "$venv/bin/python" -c "import bpy" 2>/dev/null || { say "bpy $v: could not be installed from PyPI (see above)"; failed=1; continue; }
    touch "$venv/.rotblend-ready"
  fi
  t0=$SECONDS
  work=$(mktemp -d)
  $python -m zipfile -e "$legacy" "$work/addon"
  status=0
  say "bpy $v: $("$venv/bin/python" -c 'import bpy, sys, numpy; print(bpy.app.version_string, "on Python", sys.version.split()[0], "and NumPy", numpy.__version__)' 2>/dev/null)"
  ROTBLEND_ADDON_DIR="$work/addon" "$venv/bin/python" "$src/tests/blender/run_pytest.py" -- "$src/tests/blender" || status=1
  BLENDER_USER_RESOURCES="$work/user" "$venv/bin/python" "$src/tests/official/install_and_bake.py" "$zip" || status=1
  rm -rf "$work"
  say "bpy $v: $([ $status -eq 0 ] && echo passed || echo FAILED) in $((SECONDS - t0)) s"
  [ $status -eq 0 ] || failed=1
done
exit $failed
