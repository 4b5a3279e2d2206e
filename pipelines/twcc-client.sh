#!/bin/sh
# RTP/UDP client for twcc-server.sh: rtpbin (AVPF) with the TWCC header extension
# in its caps (so it sends transport-wide feedback) -> rtpgstdepay -> balancedec.
# Receives RTP on PORT and RTCP on PORT+1, sends its RTCP (receiver reports and
# TWCC feedback) to SERVER_HOST:PORT+5.
#   usage: twcc-client.sh SERVER_HOST PORT
set -eu
. "$(dirname "$0")/common.sh"
. "$(dirname "$0")/twcc-common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") SERVER_HOST PORT" >&2; exit 2; }
host=$1
port=$2
exec gst-launch-1.0 -e rtpbin name=rtpbin rtp-profile=avpf latency="${JITTER_MS:-50}" \
  udpsrc port="$port" caps="$RTP_CAPS,$TWCC_EXTMAP" ! rtpbin.recv_rtp_sink_0 \
  rtpbin. ! rtpgstdepay ! balancedec ! $(client_sink) \
  udpsrc port=$((port + 1)) caps=application/x-rtcp ! rtpbin.recv_rtcp_sink_0 \
  rtpbin.send_rtcp_src_0 ! udpsink host="$host" port=$((port + 5)) sync=false async=false
