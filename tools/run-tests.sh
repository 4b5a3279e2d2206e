#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The test command (README.md, and what CI runs): installs what is missing,
# fetches the real test volumes, builds, runs every test, fuzzes every parser
# of outside bytes for a bounded time (clang + libFuzzer, 8 s per target,
# fuzz/meson.build), and ends with "N passed, N failed".
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
sh tools/deps.sh
sh tests/data/fetch.sh
[ -d build ] || meson setup build
ninja -C build
status=0
meson test -C build --print-errorlogs --num-processes 2 || status=$?
logs=build/meson-logs/testlog.json

# The fuzz targets live in their own clang build; only they are built.  Every
# target (nine with GDCM) runs, two at a time, 8 s each (about 40 s); a finding (crash, sanitizer
# report, leak, timeout, out-of-memory) fails its test and this command, and
# leaves its input as build-fuzz/fuzz/corpus/fuzz_NAME-crash-... (docs/dev/reliability.md).
if command -v clang++ >/dev/null 2>&1; then
  [ -d build-fuzz ] || CXX=clang++ CC=clang meson setup build-fuzz -Dfuzzing=true -Dtests=disabled
  ninja -C build-fuzz fuzz-targets
  meson test -C build-fuzz --no-rebuild --suite fuzz --print-errorlogs --num-processes 2 || status=$?
  logs="$logs build-fuzz/meson-logs/testlog.json"
else
  echo "run-tests.sh: clang++ missing (tools/deps.sh installs clang): the fuzz targets did not run" >&2
  status=1
fi
# shellcheck disable=SC2086
python3 tools/test-summary.py $logs
exit $status
