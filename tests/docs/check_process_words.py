#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Fails when the tree speaks of the work that made it instead of what it is.

The docs and comments describe the software; the history of how it got there is in
git. Searched: every file git tracks (README.md, docs/, sources, scripts, build files),
text files only, for phrases that date, number or narrate the project's own work: a
work period named by "this", by an ordinal or by a date, a ticket named by its number
or as "the" one, and the like (PATTERNS below). A work period's word alone is a word of
the domain here (RTP, RTSP and client sessions), so only those phrasings count.

usage: check_process_words.py [SOURCE_ROOT]   (default: two directories above this file)
"""
import os
import re
import subprocess
import sys

# The words are put together from parts so that this file does not match itself.
SESSION = 'sess' + 'ion'
ISSUE = 'iss' + 'ue'
ORDINALS = r'(first|second|third|fourth|fifth|sixth|seventh|eighth|ninth|tenth|previous|last|earlier|next)'
PATTERNS = [
    (re.compile(r'\bthis ' + SESSION + r'\b', re.I), 'a work period as "this"'),
    (re.compile(r'\b' + ORDINALS + ' ' + SESSION + r"(?:'s)?\b(?! (?:of|per|at|with|for) (?:a|the|each|one|this|its) (?:client|viewer|server|stream))", re.I),
     'an ordinal work period'),
    (re.compile(r'\b' + SESSION + r's? (?:of |on )?(?:\(?20\d\d)', re.I), 'a dated work period'),
    (re.compile(r'\b' + ISSUE + r's? #?\d+', re.I), 'a ticket number'),
    (re.compile(r"\bthe " + ISSUE + r"(?:'s)?\b", re.I), 'a ticket as "the"'),
    (re.compile(r'\b(?:this|the) work (?:started|began)\b', re.I), 'the work process'),
    (re.compile(r'\bfield ' + 'notes' + r'\b', re.I), 'the notes behind the work'),
]

# Paths not searched yet: being edited elsewhere, or sources whose comments are
# rewritten separately. Empty this list once they are clean.
ALLOWLIST = (
)

SELF = ()


def tracked_files(root):
    out = subprocess.run(['git', '-C', root, 'ls-files', '-z'], check=True, capture_output=True).stdout
    return [p for p in out.decode('utf-8', 'replace').split('\0') if p]


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..')
    try:
        files = tracked_files(root)
    except (OSError, subprocess.CalledProcessError) as err:
        print(f'check_process_words: not a git checkout ({err}); skipped')
        return 77
    hits = []
    searched = 0
    for rel in files:
        if rel in SELF or any(rel == a or (a.endswith('/') and rel.startswith(a)) for a in ALLOWLIST):
            continue
        path = os.path.join(root, rel)
        if not os.path.isfile(path):
            continue
        with open(path, 'rb') as f:
            data = f.read()
        if b'\0' in data[:8192]:
            continue  # binary
        searched += 1
        for number, line in enumerate(data.decode('utf-8', 'replace').splitlines(), 1):
            for pattern, what in PATTERNS:
                m = pattern.search(line)
                if m:
                    hits.append(f'{rel}:{number}: {what}: "{m.group(0)}"')
    for h in hits:
        print(h)
    if hits:
        print(f'check_process_words: {len(hits)} lines in the tree speak of the work process', file=sys.stderr)
        return 1
    print(f'check_process_words: {searched} files, none speaks of the work process')
    return 0


if __name__ == '__main__':
    sys.exit(main())
