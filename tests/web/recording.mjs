// SPDX-License-Identifier: LGPL-2.1-or-later
// Reads web-codec-fixture's files (codec_fixture.cpp says their layout).
import { readFileSync } from 'node:fs';

export function readStream(path) {
  const b = readFileSync(path);
  const out = [];
  for (let o = 0; o < b.length;) {
    const n = b.readUInt32LE(o);
    out.push(new Uint8Array(b.buffer, b.byteOffset + o + 4, n));
    o += 4 + n;
  }
  return out;
}

export function readExpected(path) {
  const b = readFileSync(path);
  const out = [];
  for (let o = 0; o < b.length;) {
    const status = b.readUInt32LE(o);
    o += 4;
    if (status !== 0) {
      out.push({ status: status === 1 ? 'missing-reference' : 'error' });
      continue;
    }
    const u = (i) => b.readUInt32LE(o + 4 * i);
    const f = {
      status: 'ok', width: u(0), height: u(1), frameNumber: u(2), requestEcho: u(3),
      missingSlices: u(4), invalidBlocks: u(5), alpha: b.readFloatLE(o + 24), key: u(7) !== 0,
    };
    o += 32;
    const n = f.width * f.height * 4;
    f.rgba = new Uint8Array(b.buffer, b.byteOffset + o, n);
    o += n;
    out.push(f);
  }
  return out;
}
