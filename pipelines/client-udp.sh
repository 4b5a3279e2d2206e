#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The client of an interactive session over RTP/UDP (see server-udp.sh):
# rtpbin (AVPF) -> rtpbalancedepay -> balancedec -> volraynav -> window or PNGs.
# The mouse and keyboard in the window become frame requests to
# SERVER_HOST:REQUEST_PORT (volraynav); without a display the frames go to
# OUT_DIR as PNGs.  rtpbin sends receiver reports, TWCC feedback (one report
# per frame: the RTCP interval is cut to 50 ms at a 5 Mbit/s session
# bandwidth; with rtpbin's defaults AVPF batches about ten reports every
# 0.55 s), NACKs (rtprtxreceive, rtpbin's aux receiver, restores the
# retransmissions) and PLIs (balancedec asks for a key frame when a
# reference was lost anyway).  tools/rtp-client builds this pipeline.
# Ports: RTP on PORT, RTCP on PORT+1, our RTCP to SERVER_HOST:PORT+5.
#   usage: client-udp.sh SERVER_HOST [PORT [REQUEST_PORT]]     (PORT: 5000)
#   env:   NACK=0 no retransmission (PLI only); JITTER_MS the jitterbuffer's
#          wait for a missing packet (200 with retransmission: loss detection
#          plus a round trip; 50 without); LATENCY_MESSAGES=0 do not print
#          volraynav's latency messages; the rest in common.sh
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 1 ] || { echo "usage: $(basename "$0") SERVER_HOST [PORT [REQUEST_PORT]]" >&2; exit 2; }
host=$1
port=${2:-5000}
REQUEST_PORT=${3:-${REQUEST_PORT:-$((port + 10))}}
need_program "$RTP_CLIENT"
if [ "${NACK:-1}" = 1 ]; then rtx=""; JITTER_MS=${JITTER_MS:-200}; else rtx=--no-rtx; JITTER_MS=${JITTER_MS:-50}; fi
messages=""
[ "${LATENCY_MESSAGES:-1}" = 1 ] && messages=--print-latency
exec "$RTP_CLIENT" --host "$host" --port "$port" --caps "$RTP_CAPS" --pt $PT --rtx-pt $RTX_PT $rtx $messages \
  --latency "$JITTER_MS" --depayloader rtpbalancedepay \
  --sink "volraynav host=$host port=$REQUEST_PORT protocol=udp ${NAV_OPTS:-} ! $(client_sink)"
