#!/usr/bin/env python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""Writes docs/user/elements.md's element property tables from gst-inspect-1.0.

For every element of the project's plugins (`gst-inspect-1.0 balance`, `volray` and
`balanceeval` list them) this runs
`gst-inspect-1.0 ELEMENT` and prints one markdown section:

    ### ELEMENT

    | property | type, range, default | changeable while playing | description |

with one row per property the element itself defines, in gst-inspect's
(alphabetical) order; the properties whose blurb begins with "Tuning:" (research
switches, not user options) follow in a second table.  The columns are gst-inspect's own text: the type line
("Double. Range: 0.01 - 100 Default: 2.2", runs of blanks made one), the nicks of an
enum or flags type appended in parentheses, the blurb as the description.
"changeable while playing" is read from the flags line: `yes` for
GST_PARAM_MUTABLE_PLAYING, `no (up to PAUSED)` for GST_PARAM_MUTABLE_PAUSED,
`no (NULL or READY)` for GST_PARAM_MUTABLE_READY, `no` for a writable property
with none of them, `no (construct only)`, and `read-only`.

Which properties: the ones the element's own class installs.  Left out are
GstObject's `name` and `parent` and every property of the GStreamer base classes
in the element's type hierarchy (BASE_CLASS_PROPERTIES below: `num-buffers`,
`qos`, `max-errors`, `mtu`, `pt`, ...), which `gst-inspect-1.0 ELEMENT` shows.  gst-inspect does not say
which class installed a property, so the base classes' properties are named here
(as GStreamer 1.22 installs them; `automatic-eos` is GstBaseSrc's since 1.24).
An element deriving from a class not in that table is an error: decide what to
leave out and add the class.  Should a newer GStreamer add a property to a base
class, it shows up as a new row and the check below fails with it in the diff.

Usage (the plugins must be the ones gst-inspect-1.0 finds; `ninja -C build
property-docs` runs --update with the test environment of tests/meson.build):

    gen-property-docs.py                  print the sections
    gen-property-docs.py --update FILE    replace the generated part of FILE
    gen-property-docs.py --check FILE     exit 1 with a unified diff when FILE's
                                          generated part differs (the meson test
                                          `property_docs`)

The generated part of FILE lies between the lines BEGIN_MARKER and END_MARKER.
Only the Python standard library is used.
"""

import argparse
import difflib
import os
import re
import subprocess
import sys

PLUGINS = ['balance', 'volray', 'balanceeval']

# The order of the sections: the elements along a session's pipeline.  An element
# of the plugins not named here is added at the end (so none is left out); one
# named here that the plugins lack is an error.
ELEMENT_ORDER = [
    'volraysrc', 'balanceenc', 'rtpbalancepay', 'balanceshaper', 'rtpbalancedepay', 'balancedec',
    'volraynav',
]

# Properties installed by the classes above the element's own, left out of the tables.
BASE_CLASS_PROPERTIES = {
    'GObject': set(),
    'GInitiallyUnowned': set(),
    'GstObject': {'name', 'parent'},
    'GstElement': set(),
    'GstBin': {'async-handling', 'message-forward'},
    'GstBaseSrc': {'blocksize', 'do-timestamp', 'num-buffers', 'typefind', 'automatic-eos'},
    'GstPushSrc': set(),
    'GstBaseTransform': {'qos'},
    'GstVideoEncoder': {'min-force-key-unit-interval', 'qos'},
    'GstVideoDecoder': {'automatic-request-sync-point-flags', 'automatic-request-sync-points',
                        'discard-corrupted-frames', 'max-errors', 'min-force-key-unit-interval', 'qos'},
    'GstRTPBasePayload': {'auto-header-extension', 'max-ptime', 'min-ptime', 'mtu', 'onvif-no-rate-control',
                          'perfect-rtptime', 'pt', 'ptime-multiple', 'scale-rtptime', 'seqnum', 'seqnum-offset',
                          'source-info', 'ssrc', 'stats', 'timestamp', 'timestamp-offset'},
    'GstRTPBaseDepayload': {'auto-header-extension', 'max-reorder', 'source-info', 'stats'},
}

BEGIN_MARKER = '<!-- BEGIN tools/gen-property-docs.py: generated from gst-inspect-1.0, do not edit -->'
END_MARKER = '<!-- END tools/gen-property-docs.py -->'

# A property whose blurb begins so is a research switch, listed in a table of its own.
TUNING_PREFIX = 'Tuning:'
TUNING_HEAD = ('Tuning: the research switches the evaluation compares, not user options; their '
               'defaults are the measured choice.\n\n')

TABLE_HEAD = ('| property | type, range, default | changeable while playing | description |\n'
              '|---|---|---|---|\n')


class GenError(Exception):
    pass


def inspect(gst_inspect, what):
    env = dict(os.environ, LC_ALL='C', LANGUAGE='C', GST_INSPECT_NO_COLORS='1', PAGER='cat')
    try:
        proc = subprocess.run([gst_inspect, '--no-colors', what], env=env, stdout=subprocess.PIPE,
                              stderr=subprocess.PIPE, universal_newlines=True, check=False)
    except OSError as err:
        raise GenError(f'cannot run {gst_inspect}: {err}') from err
    if proc.returncode != 0:
        raise GenError(f'{gst_inspect} {what} failed ({proc.returncode}):\n{proc.stderr}')
    return proc.stdout


def plugin_elements(gst_inspect):
    """The element names of the plugins, from `gst-inspect-1.0 PLUGIN` of each."""
    names = []
    for plugin in PLUGINS:
        text = inspect(gst_inspect, plugin)
        found = False
        # "  volraysrc: Progressive volume raycaster" under the plugin details.
        for line in text.splitlines():
            m = re.match(r'^  ([a-z0-9][a-z0-9_-]*): ', line)
            if m:
                found = True
                if m.group(1) not in names:
                    names.append(m.group(1))
            m = re.match(r'^  Filename\s+(\S.*)$', line)
            if m:
                print(f'gen-property-docs: plugin {plugin} from {m.group(1)}', file=sys.stderr)
        if not found:
            raise GenError(f'gst-inspect-1.0 {plugin} lists no elements:\n{text}')
    order = [n for n in ELEMENT_ORDER if n in names]
    missing = [n for n in ELEMENT_ORDER if n not in names]
    if missing:
        raise GenError(f'plugins {", ".join(PLUGINS)} have no element {", ".join(missing)} (see ELEMENT_ORDER)')
    return order + sorted(n for n in names if n not in ELEMENT_ORDER)


def hierarchy(text):
    """Type names from GObject down to the element's own type."""
    types = []
    in_tree = False
    for line in text.splitlines():
        if line == 'GObject':
            in_tree = True
            types.append('GObject')
            continue
        if in_tree:
            m = re.match(r'^\s+\+----(\S+)$', line)
            if not m:
                break
            types.append(m.group(1))
    if len(types) < 2:
        raise GenError('no type hierarchy in the gst-inspect output')
    return types


def changeable(flags, prop):
    if 'writable' not in flags:
        return 'read-only'
    if 'construct-only' in flags:
        return 'no (construct only)'
    if 'changeable in NULL, READY, PAUSED or PLAYING state' in flags:
        return 'yes'
    if 'changeable only in NULL, READY or PAUSED state' in flags:
        return 'no (up to PAUSED)'
    if 'changeable only in NULL or READY state' in flags:
        return 'no (NULL or READY)'
    if 'changeable' in flags:
        raise GenError(f'{prop}: unknown flags "{flags}"')
    return 'no'


def properties(text):
    """(name, blurb, flags, type line, enum/flags nicks) of every property listed."""
    lines = text.splitlines()
    try:
        start = lines.index('Element Properties:') + 1
    except ValueError as err:
        raise GenError('no "Element Properties:" in the gst-inspect output') from err
    props = []
    for line in lines[start:]:
        if line and not line.startswith(' '):
            break  # the next section ("Element Signals:", ...)
        m = re.match(r'^  ([a-z0-9][a-z0-9_-]*)\s*: (.*)$', line)
        if m:
            props.append({'name': m.group(1), 'blurb': m.group(2).strip(), 'rest': []})
        elif props and line.strip():
            props[-1]['rest'].append(line.strip())
    for p in props:
        rest = p['rest']
        if len(rest) < 2 or not rest[0].startswith('flags: '):
            raise GenError(f'{p["name"]}: unexpected gst-inspect lines {rest}')
        p['flags'] = rest[0][len('flags: '):]
        p['type'] = ' '.join(rest[1].split())
        # A GstValueArray property: gst-inspect prints its default before its type.
        if p['type'].startswith('Default: ') and len(rest) > 2 and rest[2].startswith('GstValueArray'):
            p['type'] = ' '.join(rest[2].split()) + '. ' + p['type']
        # Enum and flags values: "(0): udp              - One request per UDP datagram".
        p['nicks'] = [m.group(1) for m in (re.match(r'^\((?:-?\d+|0x[0-9a-fA-F]+)\): (\S+)\s+- ', r)
                                           for r in rest[2:]) if m]
    return props


def cell(text):
    return text.replace('\\', '\\\\').replace('|', '\\|')


def element_section(gst_inspect, element):
    text = inspect(gst_inspect, element)
    types = hierarchy(text)
    skip = set()
    for base in types[:-1]:
        if base not in BASE_CLASS_PROPERTIES:
            raise GenError(f'{element} derives from {base}, which BASE_CLASS_PROPERTIES does not know: '
                           'name the properties of it to leave out')
        skip |= BASE_CLASS_PROPERTIES[base]
    rows, tuning = [], []
    for p in properties(text):
        if p['name'] in skip:
            continue
        kind = p['type'] + (f' ({", ".join(p["nicks"])})' if p['nicks'] else '')
        row = f'| `{p["name"]}` | {cell(kind)} | {changeable(p["flags"], p["name"])} | {cell(p["blurb"])} |\n'
        (tuning if p['blurb'].startswith(TUNING_PREFIX) else rows).append(row)
    out = f'### {element}\n\n'
    if rows:
        out += TABLE_HEAD + ''.join(rows)
    if tuning:
        out += ('\n' if rows else '') + TUNING_HEAD + TABLE_HEAD + ''.join(tuning)
    if not rows and not tuning:
        out += (f'No properties of its own; those of its base class {types[-2]} are listed by '
                f'`gst-inspect-1.0 {element}`.\n')
    return out


def generate(gst_inspect):
    # A blank line after the last table, so that the end marker does not touch it.
    return '\n'.join(element_section(gst_inspect, e) for e in plugin_elements(gst_inspect)) + '\n'


def split_file(path):
    with open(path, encoding='utf-8') as f:
        text = f.read()
    begin = text.find(BEGIN_MARKER + '\n')
    end = text.find(END_MARKER + '\n')
    if begin < 0 or end < begin:
        raise GenError(f'{path}: no generated part (a line "{BEGIN_MARKER}" followed later by "{END_MARKER}")')
    begin += len(BEGIN_MARKER) + 1
    return text[:begin], text[begin:end], text[end:]


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument('--gst-inspect', default='gst-inspect-1.0', help='the gst-inspect-1.0 to run')
    mode = ap.add_mutually_exclusive_group()
    mode.add_argument('--update', metavar='FILE', help="replace FILE's generated part")
    mode.add_argument('--check', metavar='FILE', help="fail with a diff when FILE's generated part differs")
    args = ap.parse_args()
    try:
        tables = generate(args.gst_inspect)
        if args.update:
            head, _, tail = split_file(args.update)
            with open(args.update, 'w', encoding='utf-8') as f:
                f.write(head + tables + tail)
        elif args.check:
            _, current, _ = split_file(args.check)
            if current != tables:
                sys.stdout.writelines(difflib.unified_diff(
                    current.splitlines(keepends=True), tables.splitlines(keepends=True),
                    fromfile=args.check, tofile='gst-inspect-1.0 (the built plugin)'))
                print(f'\n{args.check}: the property tables differ from the plugin; regenerate them '
                      'with `ninja -C build property-docs`', file=sys.stderr)
                return 1
            print(f'{args.check}: the property tables match gst-inspect-1.0')
        else:
            sys.stdout.write(tables)
    except GenError as err:
        print(f'gen-property-docs: {err}', file=sys.stderr)
        return 2
    return 0


if __name__ == '__main__':
    sys.exit(main())
