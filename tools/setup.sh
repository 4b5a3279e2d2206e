#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# One command from a fresh Debian 12 machine: installs what is missing, builds,
# and runs the main job on a built-in dataset (see README.md).
set -eu
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top"
sh tools/deps.sh
[ -d build ] || meson setup build
ninja -C build
sh tools/demo.sh build
