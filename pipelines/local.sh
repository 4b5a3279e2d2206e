#!/bin/sh
# One process, no network: SOURCE -> balanceenc -> balancedec -> window or PNGs.
#   usage: local.sh [NUM_BUFFERS]
set -eu
. "$(dirname "$0")/common.sh"
n=${1:--1}
case "$SOURCE" in videotestsrc*) SOURCE="$SOURCE num-buffers=$n" ;; esac
exec gst-launch-1.0 -e $SOURCE ! "$RAW_CAPS" ! balanceenc quality="$QUALITY" key-int-max="$KEY_INT_MAX" \
  ! balancedec ! $(client_sink)
