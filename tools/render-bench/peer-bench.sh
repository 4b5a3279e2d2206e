#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Reruns docs/results/render-peers.md's comparison on a build of your choice:
# the build's render-bench (its renderer is linked in) in peer mode, with this
# tree's vtk_peer.py and the document's volumes, frame sizes and transfer
# functions.  Further options go to `render-bench peer` and override these
# (render-bench peer --help lists them).
#
#   tools/render-bench/peer-bench.sh [--build-dir DIR] [render-bench peer options]
#   tools/render-bench/peer-bench.sh --build-dir ../other/build --sizes 256x150 --repeat 3
#
# Needs tools/deps.sh's python3-vtk9 and xvfb, and the real volumes of
# tests/data/fetch.sh.  The build must be one whose render-bench has the peer mode.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
build="$root/build"
if [ "${1:-}" = "--build-dir" ]; then
  [ $# -ge 2 ] || { echo "peer-bench.sh: --build-dir needs a value" >&2; exit 2; }
  build=$2
  shift 2
fi
bench="$build/tools/render-bench/render-bench"
[ -x "$bench" ] || { echo "peer-bench.sh: no $bench (ninja -C $build tools/render-bench/render-bench)" >&2; exit 2; }
cache="$root/tests/data/cache"
exec "$bench" peer --script "$here/vtk_peer.py" \
  --volumes "$cache/brainsmall.nhdr,$cache/KmeansTest_T1UCharRaw.nii.gz" \
  --sizes 1024x600,256x150 --tfs sparse,dense --step 0.5 --shading on --camera 30,20,2.2,35 \
  --repeat 5 --warmup 1 --out-dir render-peer-out "$@"
