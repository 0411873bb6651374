#!/usr/bin/env bash
# Official Blender builds, as PyPI's bpy (Blender's own build as a Python module), on this system:
#   scripts/official.sh RELEASE_ZIP VERSION...        (e.g. 4.2.23 4.5.18 5.0.1 on Python 3.11)
# Each VERSION gets a venv of this system's python3 with bpy==VERSION, the NumPy that release
# ships and pytest, scipy, hypothesis and matplotlib (which official builds lack: for the plots the
# command line's tests check), kept in ROTBLEND_BPY_DIR (default /var/cache/rotblend-bpy), outside the
# clone, so that a second run downloads nothing. In it: the add-on from RELEASE_ZIP (the legacy zip
# beside it, unpacked) runs the suite's Blender tests (tests/blender: bake, compare, intent, keeps,
# fit, playback) and the command line's (tests/cli, with tests/official/blender.py standing in for
# the blender executable bpy has not), and the extension zip installs through Blender's own extension
# machinery into a fresh user folder and bakes (tests/official/install_and_bake.py, in place of
# tests/cli/test_install.py, which runs `blender -c extension`). The panels' tests (tests/gui) need
# Blender's window: Debian's Blenders only (scripts/matrix.sh).
# A VERSION whose Python is not this system's fails, naming it. One that cannot be downloaded (PyPI
# lacks it, or cannot be reached) is skipped with a line naming it and pip's reason, and the run exits
# 3 where nothing failed but something was skipped (never a silent pass).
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
skipped=0
for v in "$@"; do
  case "$v" in 4.* | 5.0.*) wants=3.11 numpy="numpy<2" ;; *) wants=3.13 numpy="" ;; esac
  if [ "$wants" != "$here_py" ]; then
    say "bpy $v: needs Python $wants, this system runs $here_py: not run here"; failed=1; continue
  fi
  venv="$cache/bpy-$v"
  wanted=("bpy==$v" ${numpy:+"$numpy"} pytest scipy hypothesis matplotlib)
  if [ "$(cat "$venv/.rotblend-ready" 2>/dev/null)" != "${wanted[*]}" ]; then  # new, or made for a shorter list
    if [ ! -x "$venv/bin/python" ]; then
      say "bpy $v: making $venv (a download of about 400 MB, once)"
      $python -m venv "$venv"
    fi
    out=$("$venv/bin/pip" install -q "${wanted[@]}" 2>&1 | grep -v "^WARNING: Location" || true)
    if ! "$venv/bin/python" -c "import bpy, matplotlib" 2>/dev/null; then
      say "bpy $v: SKIPPED, not downloaded: $(grep -m 1 "^ERROR" <<<"$out" || tail -n 1 <<<"$out")"
      skipped=1
      continue
    fi
    echo "${wanted[*]}" >"$venv/.rotblend-ready"
  fi
  t0=$SECONDS
  work=$(mktemp -d)
  $python -m zipfile -e "$legacy" "$work/addon"
  status=0
  say "bpy $v: $("$venv/bin/python" -c 'import bpy, sys, numpy; print(bpy.app.version_string, "on Python", sys.version.split()[0], "and NumPy", numpy.__version__)' 2>/dev/null)"
  ROTBLEND_ADDON_DIR="$work/addon" "$venv/bin/python" "$src/tests/blender/run_pytest.py" -- "$src/tests/blender" || status=1
  mkdir -p "$work/bin"
  printf '#!/bin/sh\nexec "%s" "%s" "$@"\n' "$venv/bin/python" "$src/tests/official/blender.py" >"$work/bin/blender"
  chmod +x "$work/bin/blender"
  ROTBLEND_BLENDER="$work/bin/blender" ROTBLEND_ADDON_DIR="$work/addon" "$venv/bin/python" -m pytest -q -p no:cacheprovider \
    "$src/tests/cli" --ignore "$src/tests/cli/test_install.py" || status=1
  # Blender's own check of the zip, the script behind `blender -c extension validate`
  validate=$(find "$venv" -path "*/addons_core/bl_pkg/cli/blender_ext.py" | head -n 1)
  "$venv/bin/python" "$validate" validate "$zip" || { say "bpy $v: Blender's extension validate refuses $zip"; status=1; }
  BLENDER_USER_RESOURCES="$work/user" "$venv/bin/python" "$src/tests/official/install_and_bake.py" "$zip" || status=1
  rm -rf "$work"
  say "bpy $v: $([ $status -eq 0 ] && echo passed || echo FAILED) in $((SECONDS - t0)) s"
  [ $status -eq 0 ] || failed=1
done
[ $failed -eq 0 ] && [ $skipped -ne 0 ] && exit 3
exit $failed
