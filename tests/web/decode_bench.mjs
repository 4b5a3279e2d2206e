// SPDX-License-Identifier: LGPL-2.1-or-later
// The page's decoder (decoder.js with balance_decoder.wasm) timed per frame
// under node, over a recorded stream: one file per frame, in order, as
// multifilesink writes balanceenc's output (docs/results/web-viewer.md has
// the commands and the native counterpart).
//   node decode_bench.mjs WASM DIR [ROUNDS]
// Prints the frame size and the median and mean ms per frame over ROUNDS
// passes (default 5) through the files.  A measurement, not a test.
import { readdirSync, readFileSync } from 'node:fs';
import { join } from 'node:path';
import { performance } from 'node:perf_hooks';
import { BalanceDecoder } from '../../web/decoder.js';

const [wasm, dir, roundsArg] = process.argv.slice(2);
const rounds = Number(roundsArg || 5);
const frames = readdirSync(dir).filter((f) => f.endsWith('.bin')).sort()
  .map((f) => new Uint8Array(readFileSync(join(dir, f))));
const decoder = await BalanceDecoder.create(new Uint8Array(readFileSync(wasm)));
const times = [];
let size = '', failed = 0;
for (let r = 0; r < rounds; r += 1) {
  for (const bytes of frames) {
    const t0 = performance.now();
    const f = decoder.decode(bytes);
    const t1 = performance.now();
    if (f.status !== 'ok') failed += 1;
    else size = `${f.width}x${f.height}`;
    if (r > 0) times.push(t1 - t0);  // the first pass warms the engine up
  }
}
times.sort((a, b) => a - b);
const mean = times.reduce((a, b) => a + b, 0) / times.length;
console.log(`${size}: ${frames.length} frames x ${rounds - 1} rounds, median ${times[times.length >> 1].toFixed(3)} ms, ` +
            `mean ${mean.toFixed(3)} ms per frame${failed ? `, ${failed} not decoded` : ''}`);
