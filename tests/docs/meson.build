# SPDX-License-Identifier: LGPL-2.1-or-later
# The documents: every link and docs/ path resolves, and nothing in the tree speaks
# of the work process (the history is in git).
test('docs_links', python, args : [meson.current_source_dir() / 'check_links.py', meson.project_source_root()],
     suite : 'lint', timeout : 30)
test('docs_process_words', python,
     args : [meson.current_source_dir() / 'check_process_words.py', meson.project_source_root()],
     suite : 'lint', timeout : 30)
