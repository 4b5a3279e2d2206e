#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The client of an interactive session over RTP/TCP (see server-tcp.sh):
# tcpclientsrc -> rtpstreamdepay -> rtpbalancedepay -> balancedec -> volraynav
# -> window or PNGs in OUT_DIR.  The mouse and keyboard in the window become
# frame requests over TCP to SERVER_HOST:REQUEST_PORT.  The server learns the
# link from TCP itself, so the client sends nothing else back.
#   usage: client-tcp.sh SERVER_HOST [PORT [REQUEST_PORT]]     (PORT: 5000)
#   env:   LATENCY_MESSAGES=0 do not print volraynav's latency messages; the
#          rest in common.sh
set -eu
. "$(dirname "$0")/common.sh"
[ $# -ge 1 ] || { echo "usage: $(basename "$0") SERVER_HOST [PORT [REQUEST_PORT]]" >&2; exit 2; }
host=$1
port=${2:-5000}
REQUEST_PORT=${3:-${REQUEST_PORT:-$((port + 10))}}
# gst-launch -m prints element messages, among them volraynav-latency.
flags=-e
[ "${LATENCY_MESSAGES:-1}" = 1 ] && flags="-e -m"
exec gst-launch-1.0 $flags \
  tcpclientsrc host="$host" port="$port" ! "$RTP_STREAM_CAPS" ! rtpstreamdepay ! rtpbalancedepay ! balancedec \
  ! volraynav host="$host" port="$REQUEST_PORT" protocol=tcp ${NAV_OPTS:-} ! $(client_sink)
