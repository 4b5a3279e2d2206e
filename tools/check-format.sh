#!/bin/sh
# SPDX-License-Identifier: LGPL-2.1-or-later
# The tree follows .clang-format: every tracked C++ file is as
# clang-format writes it.  Exit 77 (skipped) without clang-format or git.
# Reformat with: git ls-files '*.cpp' '*.h' | xargs clang-format -i
top=$(cd "$(dirname "$0")/.." && pwd)
cd "$top" || exit 1
command -v clang-format >/dev/null 2>&1 || { echo "clang-format missing: skipped"; exit 77; }
git rev-parse --git-dir >/dev/null 2>&1 || { echo "not a git checkout: skipped"; exit 77; }
files=$(git ls-files '*.cpp' '*.h')
# shellcheck disable=SC2086
if ! clang-format --dry-run -Werror $files; then
  echo "check-format: the files above differ from .clang-format; run: git ls-files '*.cpp' '*.h' | xargs clang-format -i" >&2
  exit 1
fi
echo "check-format: $(echo "$files" | wc -w) files as .clang-format writes them"
