#!/usr/bin/env bash
# The whole test suite: installs what is missing, configures, builds, runs ctest (C++ tests, the
# Python module's tests, and the add-on's tests in headless Blender).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/build.sh
export PATH="/usr/bin:$PATH"
ctest --preset default "$@"
