#!/bin/sh
# RTP/UDP client: rtpbin (AVPF) -> DEPAYLOADER -> balancedec -> window or PNGs.
# Receives RTP on PORT and RTCP on PORT+1, sends its RTCP to SERVER_HOST:PORT+5.
#
# Loss repair, two ways:
# * retransmission (RFC 4588): a gap in the sequence numbers makes rtpbin's
#   jitterbuffer send a NACK; the server's rtprtxsend resends the packet as
#   payload type 97 and rtprtxreceive restores it in time for the frame.
#   rtprtxreceive must be rtpbin's aux receiver ("request-aux-receiver"), which
#   gst-launch cannot connect, so this runs tools/rtp-client (the same
#   pipeline, built in code) when it is built.  NACK=0 turns retransmission off.
# * key frames: a frame whose reference was lost anyway is not shown;
#   balancedec asks for a key unit, rtpbin sends it as RTCP PLI, the server
#   codes a key frame.
# Without tools/rtp-client the script falls back to gst-launch with key frames
# only (and says so).  LATENCY (ms) must cover loss detection plus one round
# trip: default 200 with retransmission, 50 without.
#   usage: client-udp.sh SERVER_HOST PORT
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 2 ] || { echo "usage: $(basename "$0") SERVER_HOST PORT" >&2; exit 2; }
host=$1
port=$2
NACK=${NACK:-1}
if [ -x "$RTP_CLIENT" ]; then
  if [ "$NACK" = 1 ]; then rtx=""; LATENCY=${LATENCY:-200}; else rtx=--no-rtx; LATENCY=${LATENCY:-50}; fi
  exec "$RTP_CLIENT" --host "$host" --port "$port" --caps "$RTP_CAPS" --pt $PT --rtx-pt $RTX_PT $rtx \
    --latency "$LATENCY" --depayloader "$DEPAYLOADER" --sink "$(client_sink)"
fi
[ "$NACK" = 1 ] && echo "$(basename "$0"): $RTP_CLIENT is not built" \
  "(ninja -C $BUILD_DIR tools/rtp-client/rtp-client); running gst-launch-1.0 without" \
  "retransmission, loss is repaired by key frames only" >&2
LATENCY=${LATENCY:-50}
exec gst-launch-1.0 -e rtpbin name=rtpbin rtp-profile=avpf latency="$LATENCY" \
  udpsrc port="$port" caps="$RTP_CAPS" ! rtpbin.recv_rtp_sink_0 \
  rtpbin. ! $DEPAYLOADER ! balancedec ! $(client_sink) \
  udpsrc port=$((port + 1)) ! rtpbin.recv_rtcp_sink_0 \
  rtpbin.send_rtcp_src_0 ! udpsink host="$host" port=$((port + 5)) sync=false async=false
