#!/bin/sh
# The main job on a built-in dataset: renders the supernova progressively,
# compresses and decodes it when the codec elements are built, and writes the
# picture a person can look at to BUILD/demo/.
set -eu
build=${1:-build}
top=$(cd "$(dirname "$0")/.." && pwd)
out="$top/$build/demo"
mkdir -p "$out"
export GST_PLUGIN_PATH="$top/$build/gst${GST_PLUGIN_PATH:+:$GST_PLUGIN_PATH}"

src="volraysrc dataset=supernova dataset-size=128 frame-time=0 num-buffers=1 ! video/x-raw,width=512,height=384"
if gst-inspect-1.0 balanceenc >/dev/null 2>&1 && gst-inspect-1.0 balancedec >/dev/null 2>&1; then
  chain="$src ! balanceenc ! balancedec ! pngenc ! filesink location=$out/supernova.png"
  what="rendered, encoded with balanceenc and decoded with balancedec"
else
  chain="$src ! pngenc ! filesink location=$out/supernova.png"
  what="rendered"
fi
echo "demo: gst-launch-1.0 $chain"
# shellcheck disable=SC2086
gst-launch-1.0 -q $chain
echo "demo: $what -> $out/supernova.png"
