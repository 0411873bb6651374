#!/usr/bin/env bash
# The whole test suite: installs what is missing, configures, builds, runs ctest (C++ tests, the
# Python module's tests, and the add-on's tests in headless Blender).
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
export PATH="/usr/bin:$PATH"  # Debian's python3 and blender, ahead of any pyenv
cmake --preset default >/dev/null
cmake --build --preset default
ctest --preset default "$@"
