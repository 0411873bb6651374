#!/usr/bin/env bash
# Installs the Debian packages rotblend builds, tests and runs with, where any is missing, and the
# lint's pinned tools (scripts/lint-tools.sh; ROTBLEND_LINT=0 leaves them out). Quiet and quick when
# all are there. Uses sudo where not root.
set -euo pipefail

packages=(blender cmake g++ make pybind11-dev libeigen3-dev python3-dev python3-venv python3-numpy python3-scipy
          python3-pytest python3-hypothesis python3-matplotlib python3-pyflakes python3-distributed libgtest-dev
          libbenchmark-dev xvfb xauth)

# the sanitizer build and the fuzz harnesses (scripts/test.sh): clang and its runtime libraries
if [ "${ROTBLEND_SANITIZE:-1}" != 0 ]; then
  clang_version=$(apt-cache policy clang 2>/dev/null | sed -n 's/ *Candidate: 1:\([0-9]*\).*/\1/p')
  packages+=(clang "libclang-rt-${clang_version:-14}-dev")
fi

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
lint() {  # the lint's pinned tools (scripts/lint-tools.sh), unless ROTBLEND_LINT=0
  [ "${ROTBLEND_LINT:-1}" = 0 ] || "$(dirname "$0")/lint-tools.sh"
}
[ ${#missing[@]} -eq 0 ] && { lint; exit 0; }

if ! command -v apt-get >/dev/null; then
  echo "rotblend: missing ${missing[*]}, and this is no Debian/Ubuntu system (no apt-get): install them by hand" >&2
  exit 1
fi
sudo=""
[ "$(id -u)" -eq 0 ] || sudo="sudo"
echo "rotblend: installing ${missing[*]}" >&2
$sudo apt-get update -qq
DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
lint
