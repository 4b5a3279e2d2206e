#!/bin/sh
# RTP/UDP client: rtpbin (AVPF) -> rtpgstdepay -> balancedec -> window or PNGs.
# Receives RTP on PORT and RTCP on PORT+1, sends its RTCP to SERVER_HOST:PORT+5.
# A frame whose reference was lost is not shown: balancedec asks for a key unit,
# rtpbin sends it to the server as RTCP PLI, the server codes a key frame.
#
# Retransmission: the server's rtprtxsend answers NACKs, but rtprtxreceive only
# works inside rtpbin (its "request-aux-receiver" signal), which gst-launch
# cannot connect; placed in front of rtpbin it never sees the jitterbuffer's
# requests and drops every retransmission.  So NACKs are off here by default
# (NACK=1 turns them on, for receivers that can use them).
#   usage: client-udp.sh SERVER_HOST PORT
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") SERVER_HOST PORT" >&2; exit 2; }
host=$1
port=$2
LATENCY=${LATENCY:-50}
if [ "${NACK:-0}" = 1 ]; then nack=true; else nack=false; fi
exec gst-launch-1.0 -e rtpbin name=rtpbin rtp-profile=avpf latency="$LATENCY" do-retransmission=$nack \
  udpsrc port="$port" caps="$RTP_CAPS" ! rtpbin.recv_rtp_sink_0 \
  rtpbin. ! rtpgstdepay ! balancedec ! $(client_sink) \
  udpsrc port=$((port + 1)) ! rtpbin.recv_rtcp_sink_0 \
  rtpbin.send_rtcp_src_0 ! udpsink host="$host" port=$((port + 5)) sync=false async=false
