#!/bin/sh
# RTP/UDP server with the controller: volraysrc -> balanceenc (adaptive alpha,
# steering volraysrc) -> rtpgstpay with the TWCC header extension -> rtpbin (AVPF).
# The client's TWCC feedback reaches balanceenc as RTPTWCCPackets events (its
# bandwidth estimate), RTCP receiver reports give the round trip.  Sends RTP to
# CLIENT_HOST:PORT and RTCP to PORT+1; listens for the client's RTCP on PORT+5.
#   usage: twcc-server.sh CLIENT_HOST PORT
#   env: LATENCY_MS (150), BANDWIDTH (start value, bytes/s, 2e6), QUALITY (0 = adaptive)
#        and the settings of common.sh; SOURCE defaults to a live volraysrc.
set -eu
SOURCE=${SOURCE:-volraysrc is-live=true}
QUALITY=${QUALITY:-0}
. "$(dirname "$0")/common.sh"
. "$(dirname "$0")/twcc-common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") CLIENT_HOST PORT" >&2; exit 2; }
host=$1
port=$2
exec gst-launch-1.0 -e -m rtpbin name=rtpbin rtp-profile=avpf \
  $SOURCE ! "$RAW_CAPS" \
  ! balanceenc quality="$QUALITY" latency="${LATENCY_MS:-150}" bandwidth="${BANDWIDTH:-2e6}" \
  ! rtpgstpay pt=$PT config-interval=1 mtu=1400 ! "$TWCC_RTP_CAPS" \
  ! rtpbin.send_rtp_sink_0 \
  rtpbin.send_rtp_src_0 ! udpsink host="$host" port="$port" sync=false async=false \
  rtpbin.send_rtcp_src_0 ! udpsink host="$host" port=$((port + 1)) sync=false async=false \
  udpsrc port=$((port + 5)) caps=application/x-rtcp ! rtpbin.recv_rtcp_sink_0
