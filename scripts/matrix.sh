#!/usr/bin/env bash
# The Blender matrix: the README's test command (scripts/test.sh) on this machine's Blender, and inside
# a Debian 13 "trixie" root (Blender 4.3.2, Python 3.13, GCC 14) and a Debian sid root (Blender 5.2.2,
# Python 3.14, GCC 16, Eigen 5), each run there as a user of that system runs it. The roots are made
# with debootstrap and kept in ROTBLEND_MATRIX_DIR (default /var/cache/rotblend-matrix), outside the
# clone, for the next run; each run copies the working tree into the root afresh (no build carried
# over). Needs root (debootstrap, chroot, bind mounts) and Debian's archive.
#
# It also builds the one release zip on the host (build/release/addon/rotblend-*-{extension,legacy}.zip):
# the native module for the host's Python 3.11 and, from the roots' headers, for 3.13 and 3.14, so that
# it installs in official Blender 4.2 to 5.0 (3.11), 5.1+ (3.13) and Debian's 4.3 and 5.2. Every
# Blender of the matrix installs that same zip (ROTBLEND_RELEASE_ZIP, tests/cli/test_install.py).
#
#   scripts/matrix.sh [host] [trixie] [sid]     (default: all three; exit 1 if any fails)
#   scripts/matrix.sh --shell sid               (a shell in the sid root, for a look around)
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
cache="${ROTBLEND_MATRIX_DIR:-/var/cache/rotblend-matrix}"
mirror="${ROTBLEND_DEBIAN_MIRROR:-http://deb.debian.org/debian}"

say() { echo "rotblend matrix: $*" >&2; }

need_root_tools() {
  [ "$(id -u)" -eq 0 ] || { say "needs root (debootstrap, chroot, bind mounts)"; exit 1; }
  command -v debootstrap >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
}

# A minimal root of `suite`, made once. Its package lists may carry an expired Release date here:
# accepted inside the root only.
make_root() {
  local suite="$1" root="$cache/$1"
  [ -f "$root/.rotblend-root" ] && return 0
  rm -rf "$root.part"
  mkdir -p "$cache"
  say "$suite: making the root with debootstrap (about a minute)"
  if ! debootstrap --variant=minbase "$suite" "$root.part" "$mirror" >"$cache/$suite-debootstrap.log" 2>&1; then
    tail -n 20 "$cache/$suite-debootstrap.log" >&2
    say "$suite: debootstrap failed (log: $cache/$suite-debootstrap.log)"
    return 1
  fi
  echo 'Acquire::Check-Valid-Until "false";' >"$root.part/etc/apt/apt.conf.d/99rotblend-check-valid-until"
  # what a booted system has and a bare root lacks: Blender lists mounted file systems from /etc/mtab
  ln -sf ../proc/self/mounts "$root.part/etc/mtab"
  touch "$root.part/.rotblend-root"
  rm -rf "$root"
  mv "$root.part" "$root"
}

mounted=()
unmount_all() {
  local m
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    m="${mounted[$i]}"
    umount "$m" 2>/dev/null || umount -l "$m" 2>/dev/null || true
  done
  mounted=()
}
trap unmount_all EXIT

enter() {  # enter SUITE COMMAND...: runs COMMAND in the root, with /proc, /dev and /dev/pts bound
  local suite="$1" root="$cache/$1"
  shift
  for d in proc dev dev/pts; do
    mountpoint -q "$root/$d" || { mount --bind "/$d" "$root/$d"; mounted+=("$root/$d"); }
  done
  cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
  [ -e "$root/etc/mtab" ] || ln -sf ../proc/self/mounts "$root/etc/mtab"
  local status=0
  chroot "$root" /usr/bin/env -i HOME=/root TERM="${TERM:-dumb}" LANG=C.UTF-8 \
    PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin ${release_in_root:+ROTBLEND_RELEASE_ZIP=$release_in_root} \
    "$@" || status=$?
  unmount_all
  return $status
}

# The working tree (tracked and new files, not what .gitignore leaves out) into the root's /root/rotblend.
copy_tree() {
  local root="$cache/$1"
  rm -rf "$root/root/rotblend"
  mkdir -p "$root/root/rotblend"
  (cd "$src" && git ls-files -z --cached --others --exclude-standard | xargs -0 tar -c --no-recursion -f - 2>/dev/null) |
    tar -x -C "$root/root/rotblend"
}

# The root with what the project needs (its own scripts/bootstrap.sh, as a user there would run it).
ready_root() {
  make_root "$1" || return 1
  copy_tree "$1"
  say "$1: installing what the project needs (scripts/bootstrap.sh; minutes the first time)"
  enter "$1" bash -c 'cd /root/rotblend && ROTBLEND_SANITIZE=0 scripts/bootstrap.sh'
}

# The release zips, built on the host for its Python and for those of the roots.
release_zips() {
  local extra=() s inc
  for s in "$@"; do
    for inc in "$cache/$s"/usr/include/python3.*; do
      [ -f "$inc/Python.h" ] && extra+=("$inc")
    done
  done
  say "release: the zips for Python 3.$(/usr/bin/python3 -c 'import sys; print(sys.version_info[1])') and ${extra[*]##*/}"
  "$src/scripts/bootstrap.sh"
  local IFS=';'
  PATH="/usr/bin:$PATH" cmake -S "$src" -B "$src/build/release" -DROTBLEND_TESTS=OFF -DROTBLEND_BENCHMARKS=OFF \
    -DROTBLEND_EXTRA_PYTHONS="${extra[*]}" >/dev/null
  unset IFS
  PATH="/usr/bin:$PATH" cmake --build "$src/build/release" -j"$(nproc)" --target addon >/dev/null
  release=$(ls "$src"/build/release/addon/rotblend-*-extension.zip)
}

run_suite() {
  local suite="$1" t0=$SECONDS status=0
  if [ "$suite" = host ]; then
    say "host: $(blender --version 2>/dev/null | head -n 1)"
    ROTBLEND_RELEASE_ZIP="${release:-}" "$src/scripts/test.sh" || status=$?
  else
    copy_tree "$suite"
    release_in_root=""
    if [ -n "${release:-}" ]; then
      mkdir -p "$cache/$suite/root/release"
      cp "$release" "$cache/$suite/root/release/"
      release_in_root="/root/release/$(basename "$release")"
    fi
    say "$suite: the test suite inside the root"
    enter "$suite" bash -c 'cd /root/rotblend && ROTBLEND_SANITIZE=0 scripts/test.sh' || status=$?
  fi
  results+=("$suite: $([ $status -eq 0 ] && echo passed || echo "FAILED (exit $status)") in $((SECONDS - t0)) s")
  return $status
}

if [ "${1:-}" = "--shell" ]; then
  need_root_tools
  ready_root "$2"
  enter "$2" bash -c 'cd /root/rotblend && exec bash -i'
  exit
fi

suites=("$@")
[ ${#suites[@]} -gt 0 ] || suites=(host trixie sid)
for s in "${suites[@]}"; do
  case "$s" in host | trixie | sid) ;; *) say "unknown suite '$s' (host, trixie or sid)"; exit 2 ;; esac
done
[ "${suites[*]}" = host ] || need_root_tools
results=()
failed=0
roots=()
for s in "${suites[@]}"; do
  [ "$s" = host ] && continue
  t0=$SECONDS
  if ready_root "$s"; then roots+=("$s"); else results+=("$s: FAILED to make the root"); failed=1; fi
  say "$s: root ready in $((SECONDS - t0)) s"
done
release=""
# the zip serves every Python of the roots made so far, not only those of the suites asked for: a run
# of one suite tests the same zip as a run of all
made=()
for s in trixie sid; do [ -f "$cache/$s/.rotblend-root" ] && made+=("$s"); done
release_zips "${made[@]}"
for s in host "${roots[@]}"; do
  [[ " ${suites[*]} " == *" $s "* ]] || continue
  run_suite "$s" || failed=1
done
printf 'rotblend matrix: %s\n' "${results[@]}" >&2
exit $failed
