# Shared settings of the interactive session scripts (sourced, not run), on top
# of common.sh.
#   VOLRAY_OPTS  volraysrc properties, e.g. "location=/data/head.nhdr" or
#                "dataset=supernova dataset-size=128" (default: the built-in dataset)
#   KEY_INT_MAX  key frame interval (default 30: clients may join or lose packets;
#                the session scripts have no RTCP feedback)
#   LATENCY_MESSAGES=0  do not print volraynav's latency messages at the client
KEY_INT_MAX=${KEY_INT_MAX:-30}
. "$(dirname "$0")/common.sh"
VOLRAY_OPTS=${VOLRAY_OPTS:-}
SOURCE="volraysrc is-live=true $VOLRAY_OPTS"
LATENCY_MESSAGES=${LATENCY_MESSAGES:-1}
# gst-launch -m prints element messages, among them volraynav-latency.
launch_flags() { [ "$LATENCY_MESSAGES" = 1 ] && echo "-e -m" || echo "-e"; }
