#!/bin/sh
# The test command (README.md, and what CI runs): installs what is missing,
# fetches the real test volumes, builds, runs every test, and ends with
# "N passed, N failed".
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
sh tools/deps.sh
sh tests/data/fetch.sh
[ -d build ] || meson setup build
ninja -C build
status=0
meson test -C build --print-errorlogs --num-processes 2 || status=$?
python3 tools/test-summary.py build/meson-logs/testlog.json
exit $status
