#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# One process, no network: the source -> balanceenc -> balancedec -> window or
# PNGs; what a remote client would see, without the link (the bandwidth
# estimate stays at BANDWIDTH).
#   usage: local.sh [NUM_BUFFERS]     (env: see common.sh)
set -eu
KEY_INT_MAX=${KEY_INT_MAX:-0}
SLICE_SIZE=${SLICE_SIZE:-0}
. "$(dirname "$0")/common.sh"
n=${1:--1}
exec gst-launch-1.0 -e $(source_desc "num-buffers=$n") ! "$RAW_CAPS" ! $(encoder_desc) ! balancedec ! $(client_sink)
