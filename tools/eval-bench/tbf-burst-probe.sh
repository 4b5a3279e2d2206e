#!/bin/bash
# SPDX-License-Identifier: LGPL-2.1-or-later
# What a frame-sized burst gets through tc tbf as eval-bench --link netns sets it up
# (tools/eval-bench/netns_link.cpp): two network namespaces, a veth pair at MTU 576,
# tbf at each RATE (bytes/s) on the server side; 40 bursts of 23 UDP datagrams of 548
# bytes (12.6 kB, a 256x150 frame at the high bandwidth), 50 ms apart (or 3x their
# time at the rate).  The receiver takes the kernel's receive timestamps
# (SO_TIMESTAMPNS), so its own scheduling does not enter; per burst the bytes after
# the first datagram over the first-to-last arrival span, median and p10 / p90 over
# the bursts, against the payload rate (548 of 590 bytes on the wire are payload).
#
#   sudo tools/eval-bench/tbf-burst-probe.sh [--peakrate] [RATE...]
#
# --peakrate adds the peak bucket earlier versions of the bench used (1.02 x the rate,
# one packet): that paces every packet by the qdisc watchdog.  Root; exit 77 where
# namespaces cannot be made.
set -eu
peak=0
if [ "${1:-}" = --peakrate ]; then peak=1; shift; fi
rates=("$@")
[ ${#rates[@]} -gt 0 ] || rates=(300000 2410000 9640000 15000000 22000000)
S=tbfprobe-s-$$ C=tbfprobe-c-$$
cleanup() { ip netns del $S 2>/dev/null || true; ip netns del $C 2>/dev/null || true; }
trap cleanup EXIT
ip netns add $S 2>/dev/null || { echo "tbf-burst-probe: cannot create network namespaces (root?)" >&2; exit 77; }
ip netns add $C
ip -n $S link add evb0 type veth peer name evb1 netns $C
ip -n $S addr add 192.0.2.1/30 dev evb0
ip -n $C addr add 192.0.2.2/30 dev evb1
ip -n $S link set evb0 mtu 576 up
ip -n $C link set evb1 mtu 576 up
for rate in "${rates[@]}"; do
  burst=$(python3 -c "print(max(2 * (576 + 14), round($rate * 0.0002)))")
  extra=()
  [ $peak = 1 ] && extra=(peakrate "$(python3 -c "print(round($rate * 8 * 1.02))")bit")
  tc -n $S qdisc replace dev evb0 root tbf rate $((rate * 8))bit burst "$burst" "${extra[@]}" mtu 590 latency 2s
  ip netns exec $C python3 - "$rate" <<'PY' &
import socket, statistics, struct, sys
rate = float(sys.argv[1])
SO_TIMESTAMPNS = 35
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
s.setsockopt(socket.SOL_SOCKET, SO_TIMESTAMPNS, 1)
s.bind(("0.0.0.0", 5000))
s.settimeout(30)
bursts = {}
while True:
    data, anc, _, _ = s.recvmsg(2048, 1024)
    if data == b"E":
        break
    t = next(struct.unpack("qq", d[:16]) for lvl, typ, d in anc if typ == SO_TIMESTAMPNS)
    bursts.setdefault(data[0], []).append((t[0] + t[1] * 1e-9, len(data)))
r = sorted(sum(n for _, n in v[1:]) / (v[-1][0] - v[0][0]) for v in bursts.values() if len(v) > 1)
pr = rate * 548 / 590
print("tbf %6.2f MB/s (payload %6.2f): burst rate median %6.2f MB/s = %.3f of the payload rate "
      "(p10 %.3f, p90 %.3f), %d bursts" % (rate / 1e6, pr / 1e6, statistics.median(r) / 1e6,
      statistics.median(r) / pr, r[len(r) // 10] / pr, r[9 * len(r) // 10] / pr, len(r)))
PY
  sleep 0.5
  ip netns exec $S python3 - "$rate" <<'PY'
import socket, sys, time
rate = float(sys.argv[1])
s = socket.socket(socket.AF_INET, socket.SOCK_DGRAM)
for burst in range(40):
    for i in range(23):
        s.sendto(bytes([burst]) + b"x" * 547, ("192.0.2.2", 5000))
    time.sleep(max(0.05, 3 * 23 * 590 / rate))
s.sendto(b"E", ("192.0.2.2", 5000))
PY
  wait
done
