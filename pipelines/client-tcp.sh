#!/bin/sh
# RTP over TCP client: tcpclientsrc -> rtpstreamdepay -> rtpgstdepay -> balancedec.
#   usage: client-tcp.sh SERVER_HOST PORT
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") SERVER_HOST PORT" >&2; exit 2; }
exec gst-launch-1.0 -e \
  tcpclientsrc host="$1" port="$2" \
  ! "application/x-rtp-stream,media=(string)application,clock-rate=(int)90000,encoding-name=(string)X-GST,payload=(int)$PT" \
  ! rtpstreamdepay ! rtpgstdepay ! balancedec ! $(client_sink)
