#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The main job on a built-in dataset: renders the supernova progressively,
# compresses and decodes it when the codec elements are built, and writes the
# picture a person can look at to BUILD/demo/.
set -eu
build=${1:-build}
top=$(cd "$(dirname "$0")/.." && pwd)
out="$top/$build/demo"
mkdir -p "$out"
export GST_PLUGIN_PATH="$top/$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"

rm -f "$out"/frame-*.png
if gst-inspect-1.0 balanceenc >/dev/null 2>&1 && gst-inspect-1.0 balancedec >/dev/null 2>&1; then
  # balanceenc steers volraysrc: each buffer is one refinement iteration, and the
  # encoder sends a frame when refining more would not pay within the latency
  # target (1 s here, for a CPU renderer) at the link's 2 MB/s; then the finished
  # frame repeats as tiny residual frames.
  chain="volraysrc dataset=supernova dataset-size=128 num-buffers=150 ! video/x-raw,width=512,height=384 \
    ! balanceenc latency=1000 iteration-time=50 bandwidth=2000000 ! balancedec ! pngenc ! multifilesink max-files=4 location=$out/frame-%03d.png"
  what="rendered progressively, steered and encoded by balanceenc, decoded by balancedec"
else
  chain="volraysrc dataset=supernova dataset-size=128 frame-time=0 num-buffers=1 ! video/x-raw,width=512,height=384 \
    ! pngenc ! multifilesink location=$out/frame-%03d.png"
  what="rendered"
fi
echo "demo: gst-launch-1.0 $chain"
# shellcheck disable=SC2086
eval gst-launch-1.0 -q $chain
last=$(ls "$out"/frame-*.png | tail -n 1)
cp "$last" "$out/supernova.png"
echo "demo: $what -> $out/supernova.png (the last of the frames kept in $out)"
