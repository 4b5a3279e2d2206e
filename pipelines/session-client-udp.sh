#!/bin/sh
# Interactive session client, RTP over UDP: receives the view on VIDEO_PORT and
# sends frame requests (mouse and keyboard in the window) to
# SERVER_HOST:REQUEST_PORT.  Without a display it writes PNGs to OUT_DIR.
#   usage: session-client-udp.sh SERVER_HOST VIDEO_PORT REQUEST_PORT
set -eu
. "$(dirname "$0")/session-common.sh"
[ $# -ge 3 ] || { echo "usage: $(basename "$0") SERVER_HOST VIDEO_PORT REQUEST_PORT" >&2; exit 2; }
exec gst-launch-1.0 $(launch_flags) \
  udpsrc port="$2" caps="$RTP_CAPS" ! rtpjitterbuffer latency=20 ! $DEPAYLOADER ! balancedec \
  ! volraynav host="$1" port="$3" protocol=udp ! $(client_sink)
