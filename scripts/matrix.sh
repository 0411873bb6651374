#!/usr/bin/env bash
# The Blender matrix: the README's test command (scripts/test.sh) on this machine's Blender, and inside
# a Debian root for each of the matrix's other Blenders: Debian 12 "bookworm" (Blender 3.4.1, Python
# 3.11), Debian 13 "trixie" (Blender 4.3.2, Python 3.13) and sid (Blender 5.2.2, Python 3.14, Eigen 5),
# less the one this machine is (read from /etc/debian_version). Each runs there as a user of that
# system runs it. The roots are made with debootstrap from the mirror this machine's own apt sources
# name (ROTBLEND_DEBIAN_MIRROR overrides it) and kept in ROTBLEND_MATRIX_DIR (default
# /var/cache/rotblend-matrix), outside the clone, for the next run; each run copies the working tree
# into the root afresh (no build carried over). Needs root (debootstrap, chroot, bind mounts).
#
# It also builds the one release zip on the host (build/release/addon/rotblend-*-{extension,legacy}.zip):
# the native module for the host's Python and, from the roots' headers, for theirs, so that it installs
# in official Blender 4.2 to 5.0 (3.11), 5.1+ (3.13) and Debian's Blenders. Every Blender of the matrix
# installs that same zip (ROTBLEND_RELEASE_ZIP, tests/cli/test_install.py).
#
# Then official Blender builds, PyPI's bpy (scripts/official.sh; ROTBLEND_OFFICIAL lists the releases,
# default 4.2 LTS, 4.5 LTS, 5.0 and the newest 5.x), each on the system of the matrix whose Python it
# bundles: 4.2 to 5.0 on Debian 12's 3.11, 5.1+ on Debian 13's 3.13 (the host, or that root).
#
# And the Python package (scripts/package.sh): `pip install .` into a fresh venv, and the release's
# wheels, tagged manylinux by auditwheel.
#
#   scripts/matrix.sh [host] [bookworm] [trixie] [sid] [official] [package]   (default: all of them)
#   scripts/matrix.sh --shell sid                         (a shell in the sid root, for a look around)
set -euo pipefail
src="$(cd "$(dirname "$0")/.." && pwd)"
cache="${ROTBLEND_MATRIX_DIR:-/var/cache/rotblend-matrix}"
export PATH="$PATH:/usr/sbin:/sbin"  # debootstrap and chroot, where a user's PATH leaves them out
all_suites=(bookworm trixie sid)

say() { echo "rotblend matrix: $*" >&2; }

# The suite this machine is (bookworm, trixie or sid), or "" on another system.
host_suite() {
  local v
  v=$(cat /etc/debian_version 2>/dev/null || true)
  case "$v" in
    12.* | bookworm*) echo bookworm ;;
    13.* | trixie*) echo trixie ;;
    */sid | sid) echo sid ;;
    *) echo "" ;;
  esac
}

# The Debian mirror this machine's apt sources use for its own suite (deb822 .sources files, then
# one-line sources.list entries), not a security or updates archive.
apt_mirror() {
  local files=(/etc/apt/sources.list.d/*.sources /etc/apt/sources.list /etc/apt/sources.list.d/*.list)
  local f
  for f in "${files[@]}"; do
    [ -f "$f" ] || continue
    awk '
      function plain(list,  n, w, i) { n = split(list, w, /[ \t]+/); for (i = 1; i <= n; i++) if (w[i] != "" && w[i] !~ /-/) return 1; return 0 }
      function emit(u) { if (u != "" && u !~ /security/ && plain(suites)) { print u; exit } }
      FILENAME ~ /\.sources$/ {
        if ($0 ~ /^[ \t]*$/) { if (deb) emit(uri); deb = 0; uri = ""; suites = ""; next }
        if ($1 == "Types:" && $0 ~ / deb( |$)/) deb = 1
        if ($1 == "URIs:") uri = $2
        if ($1 == "Suites:") { suites = $0; sub(/^Suites:[ \t]*/, "", suites) }
        next
      }
      $1 == "deb" { i = 2; if ($2 ~ /^\[/) { while ($i !~ /\]$/) i++; i++ } suites = $(i + 1); emit($i) }
      END { if (deb) emit(uri) }
    ' "$f" && true
  done | head -n 1
}

mirror="${ROTBLEND_DEBIAN_MIRROR:-$(apt_mirror)}"

need_root_tools() {
  [ "$(id -u)" -eq 0 ] || { say "needs root (debootstrap, chroot, bind mounts)"; exit 1; }
  command -v debootstrap >/dev/null || DEBIAN_FRONTEND=noninteractive apt-get install -y -qq debootstrap >/dev/null
  [ -n "$mirror" ] || { say "no Debian mirror in this machine's apt sources: set ROTBLEND_DEBIAN_MIRROR"; exit 1; }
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

binds=()  # more bind mounts for enter: "SOURCE:PATH-IN-ROOT", read-only
enter() {  # enter SUITE COMMAND...: runs COMMAND in the root, with /proc, /dev and /dev/pts bound
  local suite="$1" root="$cache/$1" b dst
  shift
  for d in proc dev dev/pts; do
    mountpoint -q "$root/$d" || { mount --bind "/$d" "$root/$d"; mounted+=("$root/$d"); }
  done
  for b in "${binds[@]}"; do
    dst="$root/${b#*:}"
    mkdir -p "$dst"
    mount --bind "${b%%:*}" "$dst" && mounted+=("$dst")
    mount -o remount,bind,ro "$dst" 2>/dev/null || true
  done
  cp -L /etc/resolv.conf "$root/etc/resolv.conf" 2>/dev/null || true
  [ -e "$root/etc/mtab" ] || ln -sf ../proc/self/mounts "$root/etc/mtab"
  # pip in the root reaches PyPI as this machine's pip does: through its certificates and its index
  local ca="${PIP_CERT:-${SSL_CERT_FILE:-/etc/ssl/certs/ca-certificates.crt}}" pip_env=()
  if [ -f "$ca" ]; then
    cp -L "$ca" "$root/etc/rotblend-host-certificates.crt" && pip_env+=(PIP_CERT=/etc/rotblend-host-certificates.crt)
  fi
  local index
  index=$(/usr/bin/python3 -m pip config get global.index-url 2>/dev/null || true)
  [ -n "${PIP_INDEX_URL:-$index}" ] && pip_env+=(PIP_INDEX_URL="${PIP_INDEX_URL:-$index}")
  local status=0
  chroot "$root" /usr/bin/env -i HOME=/root TERM="${TERM:-dumb}" LANG=C.UTF-8 "${pip_env[@]}" \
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
  enter "$1" bash -c 'cd /root/rotblend && ROTBLEND_SANITIZE=0 ROTBLEND_LINT=0 scripts/bootstrap.sh'
}

# The cmake folder of a pybind11 from PyPI, in a venv at $1 made once: the release's modules read
# NumPy 2's arrays (official Blender 5.1+ ship NumPy 2; Debian 12's pybind11 2.10 cannot).
pybind11_from_pypi() {
  if [ ! -f "$1/.rotblend-ready" ]; then
    rm -rf "$1"
    /usr/bin/python3 -m venv "$1" >&2
    "$1/bin/pip" install -q "pybind11>=2.12" 2>&1 | grep -v "^WARNING: Location" >&2 || true
    "$1/bin/python" -m pybind11 --cmakedir >/dev/null || { say "pybind11 could not be installed from PyPI into $1"; return 1; }
    touch "$1/.rotblend-ready"
  fi
  "$1/bin/python" -m pybind11 --cmakedir
}

# The release zips, built in the oldest system of the matrix (the host where it is Debian 12, else the
# Debian 12 root): its glibc is then the oldest any module inside needs, so that the zip loads in every
# Blender of the matrix. Modules for that system's Python and, from the other systems' headers, for
# theirs (the roots given, and the host's where the build runs in a root).
release_zips() {
  local extra=() s inc builder=host
  [ "$here_suite" != bookworm ] && [ -f "$cache/bookworm/.rotblend-root" ] && builder=bookworm
  rm -rf "$src/build/release/addon"
  if [ "$builder" = host ]; then
    for s in "$@"; do
      for inc in "$cache/$s"/usr/include/python3.*; do
        [ -f "$inc/Python.h" ] && extra+=("$inc")
      done
    done
    say "release: on the host, the zips for Python 3.$(/usr/bin/python3 -c 'import sys; print(sys.version_info[1])') and ${extra[*]##*/}"
    "$src/scripts/bootstrap.sh"
    local IFS=';'
    PATH="/usr/bin:$PATH" cmake -S "$src" -B "$src/build/release" -DROTBLEND_TESTS=OFF -DROTBLEND_BENCHMARKS=OFF \
      -DROTBLEND_EXTRA_PYTHONS="${extra[*]}" -Dpybind11_DIR="$(pybind11_from_pypi "$cache/tools")" >/dev/null
    unset IFS
    PATH="/usr/bin:$PATH" cmake --build "$src/build/release" -j"$(nproc)" --target addon >/dev/null
  else
    binds=("/usr/include:/mnt/rotblend/host/usr/include")
    for inc in /usr/include/python3.*; do [ -f "$inc/Python.h" ] && extra+=("/mnt/rotblend/host${inc}"); done
    for s in "$@"; do
      [ "$s" = bookworm ] && continue
      binds+=("$cache/$s/usr/include:/mnt/rotblend/$s/usr/include")
      for inc in "$cache/$s"/usr/include/python3.*; do
        [ -f "$inc/Python.h" ] && extra+=("/mnt/rotblend/$s/usr/include/${inc##*/}")
      done
    done
    say "release: in the bookworm root (the oldest glibc), the zips for its Python 3.11 and ${extra[*]##*/}"
    copy_tree bookworm
    local IFS=';' joined
    joined="${extra[*]}"
    unset IFS
    enter bookworm bash -c "cd /root/rotblend && source scripts/matrix.sh --functions && \
      cmake -S . -B build/release -DROTBLEND_TESTS=OFF -DROTBLEND_BENCHMARKS=OFF '-DROTBLEND_EXTRA_PYTHONS=$joined' \
      -Dpybind11_DIR=\$(pybind11_from_pypi /var/cache/rotblend-tools) >/dev/null && \
      cmake --build build/release -j$(nproc) --target addon >/dev/null" || { binds=(); return 1; }
    binds=()
    mkdir -p "$src/build/release/addon"
    cp "$cache/bookworm/root/rotblend/build/release/addon/"rotblend-*.zip "$src/build/release/addon/"
  fi
  release=$(ls "$src"/build/release/addon/rotblend-*-extension.zip)
}

# The release zips (the extension's and the legacy one beside it) into the root's /root/release;
# prints the extension zip's path there.
copy_release() {
  rm -rf "$cache/$1/root/release"
  mkdir -p "$cache/$1/root/release"
  cp "$(dirname "$release")"/rotblend-*.zip "$cache/$1/root/release/"
  echo "/root/release/$(basename "$release")"
}

run_suite() {
  local suite="$1" t0=$SECONDS status=0
  if [ "$suite" = host ]; then
    say "host: $(blender --version 2>/dev/null | head -n 1)"
    ROTBLEND_SANITIZE=1 ROTBLEND_RELEASE_ZIP="${release:-}" "$src/scripts/test.sh" || status=$?
  else
    copy_tree "$suite"
    release_in_root=""
    [ -n "${release:-}" ] && release_in_root=$(copy_release "$suite")
    say "$suite: the test suite inside the root"
    # ROTBLEND_LINT=0: the lint reads the sources, the same in every root; the host's run has it
    enter "$suite" bash -c 'cd /root/rotblend && ROTBLEND_SANITIZE=0 ROTBLEND_LINT=0 scripts/test.sh' || status=$?
  fi
  results+=("$suite: $([ $status -eq 0 ] && echo passed || echo "FAILED (exit $status)") in $((SECONDS - t0)) s")
  return $status
}

# Official builds (scripts/official.sh) on the host where its Python is theirs, else in that root.
official_versions=(${ROTBLEND_OFFICIAL:-4.2.23 4.5.18 5.0.1 5.3.1})
run_official() {
  local py suite versions v t0=$SECONDS status
  for py in 3.11 3.13; do
    versions=()
    for v in "${official_versions[@]}"; do
      case "$v" in 4.* | 5.0.*) [ $py = 3.11 ] && versions+=("$v") ;; *) [ $py = 3.13 ] && versions+=("$v") ;; esac
    done
    [ ${#versions[@]} -eq 0 ] && continue
    suite=$([ $py = 3.11 ] && echo bookworm || echo trixie)
    status=0
    if [ "$suite" = "$here_suite" ]; then
      say "official: bpy ${versions[*]} on the host (Python $py)"
      "$src/scripts/official.sh" "$release" "${versions[@]}" || status=$?
    elif [ -f "$cache/$suite/.rotblend-root" ]; then
      say "official: bpy ${versions[*]} in the $suite root (Python $py)"
      copy_tree "$suite"
      enter "$suite" bash -c "cd /root/rotblend && ROTBLEND_SANITIZE=0 scripts/bootstrap.sh && \
        scripts/official.sh $(copy_release "$suite") ${versions[*]}" || status=$?
    else
      say "official: bpy ${versions[*]} need Python $py, which neither the host nor a root of the matrix has"
      status=1
    fi
    results+=("official (bpy ${versions[*]}): $(case $status in 0) echo passed ;; 3) echo "passed, but some SKIPPED (above)" ;;
      *) echo "FAILED (exit $status)" ;; esac) in $((SECONDS - t0)) s")
    [ $status -eq 0 ] || [ $status -eq 3 ] || failed=1
    t0=$SECONDS
  done
}

[ "${1:-}" = "--functions" ] && return 0  # sourced for its functions (in a root: pybind11_from_pypi)
if [ "${1:-}" = "--shell" ]; then
  need_root_tools
  ready_root "$2"
  enter "$2" bash -c 'cd /root/rotblend && exec bash -i'
  exit
fi

here_suite=$(host_suite)
suites=("$@")
if [ ${#suites[@]} -eq 0 ]; then  # the host, and a root for each Blender of the matrix it lacks
  suites=(host)
  for s in "${all_suites[@]}"; do [ "$s" = "$here_suite" ] || suites+=("$s"); done
  suites+=(official package)
fi
for s in "${suites[@]}"; do
  case "$s" in host | bookworm | trixie | sid | official | package) ;;
    *) say "unknown suite '$s' (host, bookworm, trixie, sid, official or package)"; exit 2 ;; esac
done
say "this machine: Debian $(cat /etc/debian_version 2>/dev/null || echo '?') (${here_suite:-another system}); suites: ${suites[*]}"
case " ${suites[*]} " in *" bookworm "* | *" trixie "* | *" sid "* | *" official "*) need_root_tools ;; esac
results=()
failed=0
roots=()
for s in "${suites[@]}"; do
  [ "$s" = host ] || [ "$s" = official ] || [ "$s" = package ] && continue
  t0=$SECONDS
  if ready_root "$s"; then roots+=("$s"); else results+=("$s: FAILED to make the root"); failed=1; fi
  say "$s: root ready in $((SECONDS - t0)) s"
done
release=""
# the zip serves every Python of the roots made so far, not only those of the suites asked for: a run
# of one suite tests the same zip as a run of all
made=()
for s in "${all_suites[@]}"; do [ "$s" != "$here_suite" ] && [ -f "$cache/$s/.rotblend-root" ] && made+=("$s"); done
release_zips "${made[@]}" || { say "release: the zips could not be built"; exit 1; }
for s in host "${roots[@]}"; do
  [[ " ${suites[*]} " == *" $s "* ]] || continue
  run_suite "$s" || failed=1
done
[[ " ${suites[*]} " == *" official "* ]] && run_official
if [[ " ${suites[*]} " == *" package "* ]]; then
  t0=$SECONDS
  "$src/scripts/package.sh" "$release" && status=0 || status=$?
  results+=("package: $([ $status -eq 0 ] && echo passed || echo "FAILED (exit $status)") in $((SECONDS - t0)) s")
  [ $status -eq 0 ] || failed=1
fi
printf 'rotblend matrix: %s\n' "${results[@]}" >&2
exit $failed
