#!/bin/sh
# Interactive session server, RTP over TCP (RFC 4571): any number of clients
# connect to LISTEN_HOST:VIDEO_PORT for the shared view and to REQUEST_PORT
# (TCP) for their frame requests.
#   usage: session-server-tcp.sh LISTEN_HOST VIDEO_PORT REQUEST_PORT
#   e.g.   session-server-tcp.sh 0.0.0.0 5000 5010
set -eu
. "$(dirname "$0")/session-common.sh"
[ $# -ge 3 ] || { echo "usage: $(basename "$0") LISTEN_HOST VIDEO_PORT REQUEST_PORT" >&2; exit 2; }
exec gst-launch-1.0 -e \
  $SOURCE request-address="$1" request-port="$3" request-protocol=tcp ! "$RAW_CAPS" \
  ! balanceenc quality="$QUALITY" key-int-max="$KEY_INT_MAX" slice-size=0 \
  ! rtpgstpay pt=$PT config-interval=1 ! rtpstreampay \
  ! tcpserversink host="$1" port="$2" sync=false sync-method=latest-keyframe
