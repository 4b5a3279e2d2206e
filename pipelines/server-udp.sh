#!/bin/sh
# RTP/UDP server: SOURCE -> balanceenc -> PAYLOADER -> rtprtxsend -> rtpbin (AVPF).
# Sends RTP to CLIENT_HOST:PORT and RTCP to CLIENT_HOST:PORT+1; listens for the
# client's RTCP (receiver reports, NACK, PLI) on PORT+5.  A PLI from the client
# reaches balanceenc as a force-key-unit event and the next frame is a key frame;
# a NACK makes rtprtxsend resend the packet as payload type RTX_PT (97) on its
# own SSRC (RFC 4588), from the last second of packets it keeps.
# LOSS=P drops each outgoing RTP packet (retransmissions too) with probability
# P (netsim, gst-plugins-bad), to try the repair on loopback.
#   usage: server-udp.sh CLIENT_HOST PORT
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") CLIENT_HOST PORT" >&2; exit 2; }
host=$1
port=$2
lossy=""
[ -n "${LOSS:-}" ] && lossy="netsim drop-probability=$LOSS !"
exec gst-launch-1.0 -e rtpbin name=rtpbin rtp-profile=avpf \
  $SOURCE ! "$RAW_CAPS" ! balanceenc quality="$QUALITY" key-int-max="$KEY_INT_MAX" slice-size="$SLICE_SIZE" \
  ! $PAYLOADER pt=$PT mtu=1400 $PAYLOADER_OPTS \
  ! rtprtxsend payload-type-map="$RTX_PT_MAP" max-size-time=1000 \
  ! rtpbin.send_rtp_sink_0 \
  rtpbin.send_rtp_src_0 ! $lossy udpsink host="$host" port="$port" \
  rtpbin.send_rtcp_src_0 ! udpsink host="$host" port=$((port + 1)) sync=false async=false \
  udpsrc port=$((port + 5)) ! rtpbin.recv_rtcp_sink_0
