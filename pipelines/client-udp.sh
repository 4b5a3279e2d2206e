#!/bin/sh
# RTP/UDP client: rtpbin (AVPF, NACK retransmission) -> rtpgstdepay -> balancedec.
# Receives RTP on PORT and RTCP on PORT+1, sends its RTCP to SERVER_HOST:PORT+5.
# A frame whose reference was lost is not shown: balancedec asks for a key unit,
# rtpbin sends it to the server as RTCP PLI.
#   usage: client-udp.sh SERVER_HOST PORT
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") SERVER_HOST PORT" >&2; exit 2; }
host=$1
port=$2
LATENCY=${LATENCY:-50}
exec gst-launch-1.0 -e rtpbin name=rtpbin rtp-profile=avpf latency="$LATENCY" do-retransmission=true \
  udpsrc port="$port" caps="$RTP_CAPS" \
  ! rtprtxreceive payload-type-map="application/x-rtp-pt-map,$PT=(uint)$RTX_PT" \
  ! rtpbin.recv_rtp_sink_0 \
  rtpbin. ! rtpgstdepay ! balancedec ! $(client_sink) \
  udpsrc port=$((port + 1)) ! rtpbin.recv_rtcp_sink_0 \
  rtpbin.send_rtcp_src_0 ! udpsink host="$host" port=$((port + 5)) sync=false async=false
