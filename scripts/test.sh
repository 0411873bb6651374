#!/usr/bin/env bash
# The whole test suite: installs what is missing, configures, builds, runs ctest (C++ tests, the
# Python module's tests, and the add-on's tests in headless Blender); then the C++ tests again under
# AddressSanitizer and UndefinedBehaviorSanitizer, and a short run of each fuzz harness (the preset
# "sanitize", clang; ROTBLEND_SANITIZE=0 leaves it out, as the Blender matrix's roots do).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
export PATH="/usr/bin:$PATH"
ctest --preset default "$@"
if [ "${ROTBLEND_SANITIZE:-1}" != 0 ]; then
  cmake --preset sanitize >/dev/null
  cmake --build --preset sanitize >/dev/null
  ctest --preset sanitize
fi
