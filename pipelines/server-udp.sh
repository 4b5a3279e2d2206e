#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The server of an interactive session over RTP/UDP.  With client-udp.sh that
# is the whole session, two commands:
#   server$ pipelines/server-udp.sh CLIENT_HOST
#   client$ pipelines/client-udp.sh SERVER_HOST
# volraysrc renders what the client asks for (frame requests, UDP, on
# REQUEST_PORT); balanceenc, adaptive by default, refines and codes each frame
# for the bandwidth the network reports; rtpbalancepay sends it in
# independently decodable slices with the TWCC header extension through
# rtpbin (AVPF).  The client's RTCP comes back: TWCC feedback (the bandwidth
# estimate), receiver reports (round trip, loss), NACK (rtprtxsend, rtpbin's
# aux sender, resends the packet as payload type 97) and PLI (the next frame
# is a key frame).  tools/rtp-server builds this pipeline; gst-launch cannot
# hook balanceenc to its rtpbin nor give rtpbin an aux sender.
# Ports: RTP to CLIENT_HOST:PORT, RTCP to CLIENT_HOST:PORT+1, the client's
# RTCP arrives on PORT+5, frame requests on REQUEST_PORT (default PORT+10).
#   usage: server-udp.sh CLIENT_HOST [PORT [REQUEST_PORT]]     (PORT: 5000)
#   env:   NACK=0 no retransmission; LOSS=P drop outgoing RTP packets with
#          probability P (netsim), to try the repair; the rest in common.sh
set -eu
KEY_INT_MAX=${KEY_INT_MAX:-0}
SLICE_SIZE=${SLICE_SIZE:-600}
. "$(dirname "$0")/common.sh"
[ $# -ge 1 ] || { echo "usage: $(basename "$0") CLIENT_HOST [PORT [REQUEST_PORT]]" >&2; exit 2; }
host=$1
port=${2:-5000}
REQUEST_PORT=${3:-${REQUEST_PORT:-$((port + 10))}}
need_program "$RTP_SERVER"
rtx=""
[ "${NACK:-1}" = 1 ] || rtx=--no-rtx
exec "$RTP_SERVER" --transport udp --host "$host" --port "$port" --pt $PT --rtx-pt $RTX_PT $rtx \
  ${LOSS:+--loss "$LOSS"} $(server_flags) \
  --source "$(source_desc "request-port=$REQUEST_PORT request-protocol=udp") ! $RAW_CAPS ! $(encoder_desc) ! rtpbalancepay pt=$PT mtu=1400"
