#!/bin/sh
# RTP over TCP (RFC 4571 framing, rtpstreampay) server: listens on HOST:PORT.
# TCP has no RTCP path back, so key frames come every KEY_INT_MAX frames
# (default here 30) for clients that connect mid-stream.
#   usage: server-tcp.sh HOST PORT     (HOST: the address to listen on, e.g. 0.0.0.0)
set -eu
KEY_INT_MAX=${KEY_INT_MAX:-30}
. "$(dirname "$0")/common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") LISTEN_HOST PORT" >&2; exit 2; }
exec gst-launch-1.0 -e \
  $SOURCE ! "$RAW_CAPS" ! balanceenc quality="$QUALITY" key-int-max="$KEY_INT_MAX" slice-size=0 \
  ! rtpgstpay pt=$PT config-interval=1 ! rtpstreampay \
  ! tcpserversink host="$1" port="$2" sync-method=latest-keyframe
