#!/bin/sh
# Interactive session server, RTP over UDP: volraysrc renders what the clients
# ask for (frame requests on UDP REQUEST_PORT), balanceenc codes it, and
# multiudpsink sends the one shared view to every client at CLIENT_HOST:VIDEO_PORT.
#   usage: session-server-udp.sh CLIENT_HOSTS VIDEO_PORT REQUEST_PORT
#   CLIENT_HOSTS: one host or a comma list (each client listens on VIDEO_PORT)
#   e.g.   session-server-udp.sh 192.168.1.20,192.168.1.21 5000 5010
set -eu
. "$(dirname "$0")/session-common.sh"
[ $# -ge 3 ] || { echo "usage: $(basename "$0") CLIENT_HOSTS VIDEO_PORT REQUEST_PORT" >&2; exit 2; }
clients=""
for h in $(echo "$1" | tr ',' ' '); do clients="${clients:+$clients,}$h:$2"; done
exec gst-launch-1.0 -e \
  $SOURCE request-port="$3" request-protocol=udp ! "$RAW_CAPS" \
  ! balanceenc quality="$QUALITY" key-int-max="$KEY_INT_MAX" slice-size="$SLICE_SIZE" \
  ! $PAYLOADER pt=$PT mtu=1400 $PAYLOADER_OPTS \
  ! multiudpsink clients="$clients" sync=false
