#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Installs the Debian 12 packages the project needs, only those missing
# (idempotent: nothing is downloaded when everything is there).
# libsoup-3.0-dev is for volray-server's browser viewer (--http).
# python3-vtk9, xvfb, xauth and python3-numpy are for `render-bench peer` (VTK's
# volume mappers under xvfb-run) and its test only; the build does not need them.
set -eu

# cmake: meson finds GDCM (libgdcm-dev, DICOM) through its CMake package.
packages="meson ninja-build pkg-config g++ python3 python3-matplotlib
  libgstreamer1.0-dev libgstreamer-plugins-base1.0-dev libgstrtspserver-1.0-dev libsoup-3.0-dev gstreamer1.0-tools
  gstreamer1.0-plugins-base gstreamer1.0-plugins-good gstreamer1.0-plugins-bad
  gstreamer1.0-plugins-ugly gstreamer1.0-libav
  libegl-dev libgl-dev libegl-mesa0 libgl1-mesa-dri
  libeigen3-dev liblz4-dev libglm-dev libnifti2-dev libniftiio-dev zlib1g-dev libpng-dev
  libgtest-dev libjpeg-dev ffmpeg clang clang-format libclang-rt-14-dev
  libgdcm-dev cmake python3-vtk9 xvfb xauth python3-numpy"

missing=""
for p in $packages; do
  status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
  case "$status" in
    *"install ok installed"*) ;;
    *) missing="$missing $p" ;;
  esac
done

SUDO=""
[ "$(id -u)" = 0 ] || SUDO=sudo
if [ -z "$missing" ]; then
  echo "deps.sh: all packages present"
else
  echo "deps.sh: installing:$missing"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $missing
fi

# The browser viewer (web/, docs/design/web-viewer.md), optional: the
# WebAssembly toolchain, LZ4's C sources from Debian's source package
# (unpacked into subprojects/lz4-debian, git-ignored), Chromium, Firefox ESR
# and puppeteer-core for the browser tests.  `tools/deps.sh --no-web` (or
# BALANCE_NO_WEB=1) leaves it out; a failure here only warns, since the build
# and the tests skip what is absent.
web=1
for a in "$@"; do [ "$a" = --no-web ] && web=0; done
[ "${BALANCE_NO_WEB:-0}" = 1 ] && web=0
[ "$web" = 1 ] || exit 0
top=$(cd "$(dirname "$0")/.." && pwd)
web_step() {
  web_missing=""
  for p in wasi-libc libc++-dev-wasm32 libc++abi-14-dev-wasm32 libclang-rt-dev-wasm32 lld dpkg-dev chromium firefox-esr npm; do
    status=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
    case "$status" in *"install ok installed"*) ;; *) web_missing="$web_missing $p" ;; esac
  done
  command -v node >/dev/null 2>&1 && command -v npm >/dev/null 2>&1 && web_missing=$(echo "$web_missing" | sed 's/ npm//')
  if [ -n "$web_missing" ]; then
    echo "deps.sh: web: installing:$web_missing"
    $SUDO apt-get update
    # shellcheck disable=SC2086
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends $web_missing || return 1
  fi
  lz4dir="$top/subprojects/lz4-debian"
  if [ ! -f "$lz4dir/lib/lz4.c" ]; then
    # The source of the very liblz4 the native build links.
    if ! grep -rqs '^Types:.*deb-src\|^deb-src' /etc/apt/sources.list /etc/apt/sources.list.d/; then
      # deb-src twins of the machine's own Debian entries (the same mirrors).
      echo "deps.sh: web: adding deb-src entries beside the Debian ones"
      for f in /etc/apt/sources.list.d/*.sources; do
        grep -qs debian-archive-keyring "$f" && sed 's/^Types: deb$/Types: deb-src/' "$f" && echo
      done | $SUDO tee /etc/apt/sources.list.d/balance-deb-src.sources >/dev/null
      lines=$(grep -s '^deb .*/debian' /etc/apt/sources.list | sed 's/^deb /deb-src /' || true)
      [ -z "$lines" ] || echo "$lines" | $SUDO tee /etc/apt/sources.list.d/balance-deb-src.list >/dev/null
      $SUDO apt-get update
    fi
    tmp=$(mktemp -d)
    chmod 755 "$tmp"  # apt's download user writes there
    (cd "$tmp" && apt-get source --download-only lz4 >/dev/null && dpkg-source --no-check -x lz4_*.dsc lz4 >/dev/null) || { rm -rf "$tmp"; return 1; }
    mkdir -p "$top/subprojects"
    rm -rf "$lz4dir"
    mv "$tmp/lz4" "$lz4dir"
    rm -rf "$tmp"
  fi
  if [ ! -d "$top/tests/web/node_modules/puppeteer-core" ]; then
    # No browser download: puppeteer-core drives Debian's /usr/bin/chromium and /usr/bin/firefox-esr.
    (cd "$top/tests/web" && PUPPETEER_SKIP_DOWNLOAD=1 npm install --no-audit --no-fund) || return 1
  fi
  echo "deps.sh: web parts present"
}
web_step || echo "deps.sh: web: setup incomplete; the web build and tests skip what is missing" >&2
