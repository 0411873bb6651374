#!/usr/bin/env bash
# The test suite: installs what is missing, configures, builds, runs ctest (C++ tests, the Python
# module's tests, and the add-on's tests in headless Blender), a few minutes. With ROTBLEND_SANITIZE=1
# (as .ci/run has it on the host) also the C++ tests again under AddressSanitizer and
# UndefinedBehaviorSanitizer, and a short run of each fuzz harness (the preset "sanitize", clang).
set -euo pipefail
cd "$(dirname "$0")/.."
export ROTBLEND_SANITIZE="${ROTBLEND_SANITIZE:-0}"  # scripts/bootstrap.sh installs clang only for it
scripts/build.sh
export PATH="/usr/bin:$PATH"
ctest --preset default "$@"
if [ "$ROTBLEND_SANITIZE" != 0 ]; then
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize >/dev/null
  ctest --preset sanitize
fi
