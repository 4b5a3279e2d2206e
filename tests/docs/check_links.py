#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Fails when README.md or a document under docs/ points at a file of the tree that is not there.

Checked in every Markdown file: the targets of links and images, `[text](target)` and
`![alt](target)`, that are relative (no scheme, not an anchor alone), resolved against
the file's own directory; and every mention of a repository path `docs/....md` (in
backticks or plain text), resolved against the repository root, since the docs name
each other that way too. An anchor (`#...`) is cut off; a link that leaves the
repository is an error as well.

usage: check_links.py [SOURCE_ROOT]   (default: two directories above this file)
"""
import os
import re
import sys

# Documents that other work creates in the same layout; a link to one of them is not
# reported while it is missing. Empty this once they are in the tree.
PENDING_TARGETS = set()

# Documents whose own links are not checked yet: they are being edited elsewhere and
# move into the layout afterwards. Empty this once they have.
UNCHECKED_SOURCES = set()

LINK = re.compile(r'!?\[[^\]]*\]\(\s*<?([^)\s>]+)>?(?:\s+"[^"]*")?\s*\)')
DOC_PATH = re.compile(r'(?<![\w./-])(docs/[\w./-]+\.md)\b')
FENCE = re.compile(r'^\s*(```|~~~)')


def markdown_files(root):
    yield 'README.md'
    for dirpath, _, names in os.walk(os.path.join(root, 'docs')):
        for name in sorted(names):
            if name.endswith('.md'):
                yield os.path.relpath(os.path.join(dirpath, name), root)


def targets(text):
    """(line number, target, kind) of every link and docs/ path mention."""
    in_fence = False
    for number, line in enumerate(text.splitlines(), 1):
        if FENCE.match(line):
            in_fence = not in_fence
        if not in_fence:
            for m in LINK.finditer(line):
                yield number, m.group(1), 'link'
        for m in DOC_PATH.finditer(line):
            yield number, m.group(1), 'path'


def check(root):
    root = os.path.realpath(root)
    problems = []
    checked = 0
    for rel in markdown_files(root):
        if rel in UNCHECKED_SOURCES:
            continue
        with open(os.path.join(root, rel), encoding='utf-8') as f:
            text = f.read()
        for number, target, kind in targets(text):
            if kind == 'link':
                if re.match(r'^[a-zA-Z][a-zA-Z0-9+.-]*:', target) or target.startswith('#'):
                    continue  # a URL, mailto:, or an anchor in the same file
                path = target.split('#', 1)[0]
                resolved = os.path.normpath(os.path.join(root, os.path.dirname(rel), path))
            else:
                resolved = os.path.normpath(os.path.join(root, target))
            checked += 1
            inside = os.path.relpath(resolved, root)
            if inside.startswith('..'):
                problems.append(f'{rel}:{number}: {target} points outside the repository')
            elif not os.path.exists(resolved) and inside not in PENDING_TARGETS:
                problem = f'{rel}:{number}: {target} ({inside}) does not exist'
                if problem not in problems:  # a link whose text names its own target
                    problems.append(problem)
    return checked, problems


def main():
    root = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), '..', '..')
    checked, problems = check(root)
    for p in problems:
        print(p)
    if problems:
        print(f'check_links: {len(problems)} dead of {checked} links and docs/ paths', file=sys.stderr)
        return 1
    print(f'check_links: {checked} links and docs/ paths resolve')
    return 0


if __name__ == '__main__':
    sys.exit(main())
