#!/usr/bin/env bash
# The lint's own tools, pinned, from PyPI: ruff (the Python sources, by pyproject.toml's [tool.ruff])
# and clang-format (the C++, by .clang-format), the same versions on every machine whatever its
# Debian ships (clang-format's output differs between Debian's 14, 19 and 21). In a venv outside the
# clone, ROTBLEND_LINT_DIR (default /var/cache/rotblend-lint), that the build's lint tests use. Quick
# and quiet when they are there.
set -euo pipefail
dir="${ROTBLEND_LINT_DIR:-/var/cache/rotblend-lint}"
tools="ruff==0.17.8 clang-format==21.1.8"
[ -f "$dir/.rotblend-ready" ] && [ "$(cat "$dir/.rotblend-ready")" = "$tools" ] && exit 0
sudo=""
[ -w "$(dirname "$dir")" ] || sudo="sudo"
echo "rotblend: installing $tools into $dir (PyPI)" >&2
$sudo rm -rf "$dir"
$sudo /usr/bin/python3 -m venv "$dir"
$sudo "$dir/bin/pip" install -q --disable-pip-version-check $tools 2>&1 | grep -v "^WARNING: Location" >&2 || true
"$dir/bin/ruff" --version >/dev/null 2>&1 && "$dir/bin/clang-format" --version >/dev/null 2>&1 || {
  echo "rotblend: $tools could not be installed from PyPI into $dir (ROTBLEND_LINT=0 builds and tests without the lint)" >&2
  exit 1
}
echo "$tools" | $sudo tee "$dir/.rotblend-ready" >/dev/null
