#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# Adds to the committed corpora (fuzz/corpus/NAME) the inputs of a campaign
# (tools/fuzz-campaign.sh, OUT/NAME/new) that reach features the committed
# ones do not (libFuzzer's -merge=1), so that the bounded CI runs start where
# the campaign got to.  The error model's campaign corpus is not merged: each
# of its inputs is a variant of the 72 KB model file (10 MB in all).
#   usage: tools/fuzz-merge-corpus.sh [OUT [TARGET...]]
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
out=${1:-/tmp/balance-fuzz-campaign}
[ $# -gt 1 ] && shift 1 || set --
targets=${*:-decoder rtp_depay frame_request nrrd nifti transfer_function camera_path}
for t in $targets; do
  mkdir -p "$top/fuzz/corpus/$t"
  before=$(ls "$top/fuzz/corpus/$t" | wc -l)
  "$top/build-fuzz/fuzz/fuzz_$t" -merge=1 -rss_limit_mb=2048 "$top/fuzz/corpus/$t" "$out/$t/new" \
    >"$out/$t.merge.log" 2>&1
  echo "$t: $before -> $(ls "$top/fuzz/corpus/$t" | wc -l) inputs"
done
