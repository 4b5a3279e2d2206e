#!/bin/sh
# Server and client of twcc-server.sh / twcc-client.sh in one process on
# 127.0.0.1, for SECONDS seconds (default 10); prints balanceenc's per-frame
# messages (alpha, bytes, iterations, bandwidth and its source: "twcc" once
# feedback arrived, "property" before).
#   usage: twcc-loopback.sh [PORT]     (default 5600; uses PORT, PORT+1, PORT+5)
#   env: SECONDS_TO_RUN (10), LATENCY_MS, BANDWIDTH, QUALITY, and common.sh's settings
set -eu
SOURCE=${SOURCE:-volraysrc is-live=true}
QUALITY=${QUALITY:-0}
WIDTH=${WIDTH:-320}
HEIGHT=${HEIGHT:-192}
FPS=${FPS:-10}
. "$(dirname "$0")/common.sh"
. "$(dirname "$0")/twcc-common.sh"
port=${1:-5600}
timeout --signal=INT "${SECONDS_TO_RUN:-10}" gst-launch-1.0 -e -m \
  rtpbin name=rbs rtp-profile=avpf \
  $SOURCE ! "$RAW_CAPS" \
  ! balanceenc quality="$QUALITY" latency="${LATENCY_MS:-150}" bandwidth="${BANDWIDTH:-2e6}" \
  ! rtpgstpay pt=$PT config-interval=1 mtu=1400 ! "$TWCC_RTP_CAPS" ! rbs.send_rtp_sink_0 \
  rbs.send_rtp_src_0 ! udpsink host=127.0.0.1 port="$port" sync=false async=false \
  rbs.send_rtcp_src_0 ! udpsink host=127.0.0.1 port=$((port + 1)) sync=false async=false \
  udpsrc address=127.0.0.1 port=$((port + 5)) caps=application/x-rtcp ! rbs.recv_rtcp_sink_0 \
  rtpbin name=rbr rtp-profile=avpf latency=50 \
  udpsrc address=127.0.0.1 port="$port" caps="$RTP_CAPS,$TWCC_EXTMAP" ! rbr.recv_rtp_sink_0 \
  rbr. ! rtpgstdepay ! balancedec ! fakesink sync=false \
  udpsrc address=127.0.0.1 port=$((port + 1)) caps=application/x-rtcp ! rbr.recv_rtcp_sink_0 \
  rbr.send_rtcp_src_0 ! udpsink host=127.0.0.1 port=$((port + 5)) sync=false async=false \
  | grep --line-buffered balanceenc-frame || true
