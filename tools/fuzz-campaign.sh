#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Runs every fuzz target of fuzz/meson.build for RUNS executions (default one
# million), one after the other, each from its committed seeds into a fresh
# corpus under OUT, and prints per target the runs, the seconds, the
# executions per second, the coverage (cov: edges, ft: features, from
# libFuzzer's last status line), the final corpus (inputs/size, as libFuzzer
# counts it) and whether it found anything: the figures of docs/dev/reliability.md.
# Run it niced on a shared machine: nice -n 19 tools/fuzz-campaign.sh.
#   usage: tools/fuzz-campaign.sh [RUNS [OUT [TARGET...]]]
# Needs the fuzz build: CXX=clang++ CC=clang meson setup build-fuzz -Dfuzzing=true
# -Dtests=disabled && ninja -C build-fuzz fuzz-targets.  A finding leaves its
# input as OUT/NAME/crash-* (or leak-, timeout-, oom-) and the log as OUT/NAME.log.
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
runs=${1:-1000000}
out=${2:-/tmp/balance-fuzz-campaign}
[ $# -gt 2 ] && shift 2 || set --
targets=${*:-decoder rtp_depay frame_request error_model nrrd nifti transfer_function camera_path}
bin=$top/build-fuzz/fuzz
printf '%-18s %8s %7s %7s %6s %6s %12s %s\n' target runs seconds exec/s cov ft corpus result
for t in $targets; do
  corpus=$out/$t
  rm -rf "$corpus"
  mkdir -p "$corpus/new"
  case $t in
    decoder) "$bin/make_corpus" "$corpus/new"; seeds=$top/fuzz/corpus/decoder ;;
    error_model) seeds="$top/control/models $top/fuzz/corpus/error_model" ;;
    *) seeds=$top/fuzz/corpus/$t ;;
  esac
  start=$(date +%s)
  rc=0
  "$bin/fuzz_$t" -runs="$runs" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$corpus/" -dict="$top/fuzz/$t.dict" "$corpus/new" $seeds >"$out/$t.log" 2>&1 || rc=$?
  end=$(date +%s)
  done_runs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/$t.log")
  last=$(grep -E '^#[0-9]+' "$out/$t.log" | tail -n 1)
  edges=$(echo "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$out/$t.log")
  size=$(echo "$last" | sed -n 's/.* corp: \([^ ]*\).*/\1/p')
  result="no finding"
  [ "$rc" -eq 0 ] || result="FINDING (exit $rc): $(ls "$corpus" | grep -v '^new$' | tr '\n' ' ')"
  printf '%-18s %8s %7s %7s %6s %6s %12s %s\n' "$t" "${done_runs:-?}" $((end - start)) "${rate:-?}" "${edges:-?}" \
    "${ft:-?}" "${size:-?}" "$result"
done
