#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The server of an interactive session over RTP/TCP (RFC 4571 framing).  With
# client-tcp.sh that is the whole session, two commands:
#   server$ pipelines/server-tcp.sh
#   client$ pipelines/client-tcp.sh SERVER_HOST
# Clients connect to LISTEN_HOST:PORT for the view (tcpserversink; any number,
# they share one view) and to REQUEST_PORT (TCP) for their frame requests.
# volraysrc renders, balanceenc, adaptive by default, codes each frame for the
# bandwidth TCP reports: there is no TWCC through rtpstreampay and no RTCP
# back, so balanceenc reads the kernel's TCP_INFO of each client connection
# (its `tcp-sink` property: the delivery rate while the sender is backlogged,
# the least round trip, the bytes not yet acknowledged).  TCP loses nothing,
# so one slice per frame (SLICE_SIZE 0); a client that connects mid-stream
# gets a key frame when it connects (balanceenc's `tcp-sink`), so no periodic
# key frame is needed (KEY_INT_MAX 0), and a still view stays exact once it is
# (each key frame would restart its lossless frames).  tools/rtp-server builds
# this pipeline; gst-launch cannot hook balanceenc to the sink.
#   usage: server-tcp.sh [LISTEN_HOST [PORT [REQUEST_PORT]]]
#          (LISTEN_HOST 0.0.0.0, PORT 5000, REQUEST_PORT PORT+10)
#   env:   see common.sh
set -eu
KEY_INT_MAX=${KEY_INT_MAX:-0}
SLICE_SIZE=${SLICE_SIZE:-0}
. "$(dirname "$0")/common.sh"
listen=${1:-0.0.0.0}
port=${2:-5000}
REQUEST_PORT=${3:-${REQUEST_PORT:-$((port + 10))}}
need_program "$RTP_SERVER"
exec "$RTP_SERVER" --transport tcp --host "$listen" --port "$port" --pt $PT $(server_flags) \
  --source "$(source_desc "request-address=$listen request-port=$REQUEST_PORT request-protocol=tcp") ! $RAW_CAPS ! $(encoder_desc) ! rtpbalancepay pt=$PT mtu=1400"
