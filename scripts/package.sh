#!/usr/bin/env bash
# The Python package as a Python user installs it, on this system's python3 (packages from PyPI):
#   scripts/package.sh [RELEASE_ZIP]       (scripts/matrix.sh runs it on the host, with its zip)
# 1. `pip install .[test]` into a fresh venv, then the package's tests (tests/python, less the add-on's
#    own core) against what was installed, with no build folder on sys.path.
# 2. With RELEASE_ZIP, the wheels inside it (one per Python: 3.11, 3.13, 3.14): auditwheel says what
#    each needs and tags it manylinux (build/release/wheels), and the one for this Python, installed
#    into another fresh venv, passes the same tests.
# 3. Where the ctest build's module (build/python) was built with a pybind11 older than 2.12 (Debian
#    12's), it refuses NumPy 2 with a clear message rather than misread its arrays.
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
release="${1:+$(realpath "$1")}"
say() { echo "rotblend package: $*" >&2; }
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
t0=$SECONDS
quiet_pip() { "$@" 2>&1 | grep -v "^WARNING: Location" || true; }

package_tests() {  # package_tests VENV: the package's tests against what VENV has installed
  (cd "$work" && "$1/bin/python" - <<'PY'
import os, numpy, rotblend
print(f"rotblend package: rotblend {rotblend.__version__} from {os.path.dirname(rotblend.__file__)}, NumPy {numpy.__version__}")
assert "site-packages" in rotblend.__file__, rotblend.__file__
for f in ("py.typed", "_core.pyi", "__init__.pyi"):
    assert os.path.exists(os.path.join(os.path.dirname(rotblend.__file__), f)), f
PY
  )
  (cd "$work" && ROTBLEND_PYTHON_DIR=/nonexistent "$1/bin/python" -m pytest -q -p no:cacheprovider "$src/tests/python" \
    --ignore "$src/tests/python/test_addon_core.py")
}

/usr/bin/python3 -m venv "$work/venv"
say "pip install $src[test] into a fresh venv (Python $("$work/venv/bin/python" -c 'import sys; print(sys.version.split()[0])'))"
quiet_pip "$work/venv/bin/pip" install -q "$src[test]"
"$work/venv/bin/python" -c "import rotblend" || { say "pip install . gave no importable rotblend"; exit 1; }
package_tests "$work/venv"

if [ -n "$release" ]; then
  mkdir -p "$work/wheels" "$src/build/release/wheels"
  rm -f "$src"/build/release/wheels/*.whl
  (cd "$work/wheels" && /usr/bin/python3 -m zipfile -e "$release" . && ls wheels/*.whl >/dev/null)
  quiet_pip "$work/venv/bin/pip" install -q auditwheel patchelf
  for w in "$work"/wheels/wheels/*.whl; do
    shown=$("$work/venv/bin/auditwheel" show "$w" 2>/dev/null | tr -s ' \n' ' ')
    say "$(basename "$w"): auditwheel: $(grep -o 'platform tag: "[^"]*"' <<<"$shown" | head -n 1), needing only \
$(grep -o '[a-z0-9_+.-]*\.so\.[0-9]* with versions {[^}]*}' <<<"$shown" | sed -E "s/ with versions \{(.*)\}/ (\1)/; s/'//g" |
  python3 -c "import re, sys; print('; '.join(l.split(' (')[0] + ' up to ' + max(re.findall(r'[A-Z]+_[0-9.]+', l), key=lambda v: [int(x) for x in re.findall(r'[0-9]+', v)]) for l in sys.stdin.read().splitlines()))")"
    PATH="$work/venv/bin:$PATH" "$work/venv/bin/auditwheel" repair -w "$src/build/release/wheels" "$w" >/dev/null 2>&1 ||
      { say "auditwheel could not repair $(basename "$w")"; exit 1; }
  done
  say "manylinux wheels: $(cd "$src/build/release/wheels" && ls | tr "\n" " ")"
  py=$(/usr/bin/python3 -c 'import sys; print("cp3%d" % sys.version_info[1])')
  /usr/bin/python3 -m venv "$work/wheel-venv"
  quiet_pip "$work/wheel-venv/bin/pip" install -q "$src"/build/release/wheels/rotblend-*-"$py"-"$py"-manylinux*.whl pytest scipy hypothesis
  package_tests "$work/wheel-venv"
fi

if ls "$src"/build/python/rotblend/_core.*.so >/dev/null 2>&1; then
  out=$(cd "$src/build/python" && "$work/venv/bin/python" -c "import rotblend" 2>&1) && status=0 || status=$?
  if grep -q "which cannot read NumPy 2 arrays" <<<"$out"; then
    say "the ctest build's module (an older pybind11) refuses NumPy 2, as it must: ${out##*ImportError: }"
  elif [ $status -ne 0 ]; then
    say "the ctest build's module fails in the venv without saying that NumPy 2 is the cause: $out"; exit 1
  fi
fi
say "passed in $((SECONDS - t0)) s"
