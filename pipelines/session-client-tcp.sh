#!/bin/sh
# Interactive session client, RTP over TCP: the view from SERVER_HOST:VIDEO_PORT,
# frame requests to SERVER_HOST:REQUEST_PORT over TCP.  Without a display it
# writes PNGs to OUT_DIR.
#   usage: session-client-tcp.sh SERVER_HOST VIDEO_PORT REQUEST_PORT
set -eu
. "$(dirname "$0")/session-common.sh"
[ $# -ge 3 ] || { echo "usage: $(basename "$0") SERVER_HOST VIDEO_PORT REQUEST_PORT" >&2; exit 2; }
exec gst-launch-1.0 $(launch_flags) \
  tcpclientsrc host="$1" port="$2" \
  ! "application/x-rtp-stream,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,payload=(int)$PT" \
  ! rtpstreamdepay ! rtpgstdepay ! balancedec \
  ! volraynav host="$1" port="$3" protocol=tcp ! $(client_sink)
