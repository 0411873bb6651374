#!/usr/bin/env bash
# Installs what is missing (scripts/bootstrap.sh), configures and builds with the default preset.
# Quick when all is there. The other scripts start with it. --quiet: the build's output only if it
# fails.
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/bootstrap.sh
export PATH="/usr/bin:$PATH"  # Debian's python3 and blender, ahead of any pyenv
cmake --preset default >/dev/null
if [ "${1:-}" = "--quiet" ]; then
  log="$(mktemp)"
  trap 'rm -f "$log"' EXIT
  echo "rotblend: building (build/)..." >&2
  cmake --build --preset default >"$log" 2>&1 || { cat "$log"; exit 1; }
else
  cmake --build --preset default
fi
