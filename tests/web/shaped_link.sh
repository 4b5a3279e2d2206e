#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Runs a command in a network namespace of its own whose loopback is a shaped
# link: tc tbf at RATE bytes/s (as tools/eval-bench/netns_link.cpp shapes its
# veth pair: burst two packets or 0.2 ms at the rate, whichever is more, no
# peakrate, latency 2 s) on `lo` with a 1500-byte MTU, so a server and its
# client both started by the command talk through it, each direction through
# the one bucket (the requests are a few hundred bytes a second).  Needs root
# and iproute2; the namespace goes when the command ends.
#   tests/web/shaped_link.sh RATE COMMAND ARGS...
set -eu
[ $# -ge 2 ] || { echo "usage: $0 RATE COMMAND ARGS..." >&2; exit 2; }
rate=$1
shift
ns=balance-web-$$
ip netns add "$ns"
trap 'ip netns del "$ns"' EXIT INT TERM
ip -n "$ns" link set lo mtu 1500 up
burst=$(awk -v r="$rate" 'BEGIN { b = r * 0.0002; if (b < 2 * 1514) b = 2 * 1514; printf "%d", b }')
tc -n "$ns" qdisc replace dev lo root tbf rate "$(awk -v r="$rate" 'BEGIN { printf "%d", r * 8 }')bit" \
  burst "$burst" mtu 1514 latency 2s
ip netns exec "$ns" "$@"
