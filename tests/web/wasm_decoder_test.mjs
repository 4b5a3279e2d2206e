// SPDX-License-Identifier: LGPL-2.1-or-later
// The WebAssembly decoder (web/decoder.js over balance_decoder.wasm) gives the
// same bytes as codec/'s native Decoder for the same stream:
//   node wasm_decoder_test.mjs FIXTURE_EXE WASM WORKDIR
// FIXTURE_EXE (codec_fixture.cpp) encodes the stream and decodes it natively.
import { execFileSync } from 'node:child_process';
import { readFileSync } from 'node:fs';
import { join } from 'node:path';
import { BalanceDecoder } from '../../web/decoder.js';
import { readExpected, readStream } from './recording.mjs';

const [fixture, wasm, dir] = process.argv.slice(2);
const streamPath = join(dir, 'web-stream.bin'), expectedPath = join(dir, 'web-expected.bin');
execFileSync(fixture, [streamPath, expectedPath], { stdio: ['ignore', 'ignore', 'inherit'] });
const stream = readStream(streamPath), expected = readExpected(expectedPath);

const dec = await BalanceDecoder.create(readFileSync(wasm));
let failed = 0, decoded = 0;
const fail = (i, what) => {
  console.error(`message ${i}: ${what}`);
  failed += 1;
};
for (let i = 0; i < stream.length; ++i) {
  const got = dec.decode(stream[i]), want = expected[i];
  if (got.status !== want.status) {
    fail(i, `status ${got.status} (${got.message || ''}), native ${want.status}`);
    continue;
  }
  if (want.status === 'error' && got.kind !== 'bitstream') fail(i, `error kind ${got.kind}: ${got.message}`);
  if (want.status !== 'ok') continue;
  for (const k of ['width', 'height', 'frameNumber', 'requestEcho', 'missingSlices', 'invalidBlocks', 'alpha', 'key'])
    if (got[k] !== want[k]) fail(i, `${k} ${got[k]}, native ${want[k]}`);
  const a = got.rgba, b = want.rgba;
  if (a.length !== b.length) {
    fail(i, `${a.length} RGBA bytes, native ${b.length}`);
    continue;
  }
  let diff = 0, first = -1;
  for (let j = 0; j < a.length; ++j)
    if (a[j] !== b[j]) {
      if (first < 0) first = j;
      ++diff;
    }
  if (diff) fail(i, `${diff} of ${a.length} bytes differ, first at ${first}: ${a[first]} vs ${b[first]}`);
  decoded += 1;
}
// Malformed frames by the hundred: the shadow stack pointer comes back after
// each trap, the instance is replaced after a run of them, and the decoder
// goes on with the next key frame.
const sp = dec.x.__stack_pointer.value;
let restarting = 0;
for (let i = 0; i < 100; ++i) {
  const got = dec.decode(stream[7]);  // the truncated message
  if (got.kind === 'restarting') ++restarting;
  else if (got.status !== 'error') fail(-1, `a malformed frame gave ${got.status}`);
  else if (dec.x.__stack_pointer.value !== sp) fail(-1, 'the stack pointer moved after a trap');
}
await dec.pending;
if (dec.restarts !== 1 || restarting === 0) fail(-1, `${dec.restarts} restarts, ${restarting} refusals while restarting`);
const again = dec.decode(stream[0]);
if (again.status !== 'ok' || Buffer.compare(Buffer.from(again.rgba), Buffer.from(expected[0].rgba)) !== 0)
  fail(-1, 'the key frame after a restart did not decode as natively');
const statuses = expected.map((e) => e.status);
for (const s of ['ok', 'missing-reference', 'error'])
  if (!statuses.includes(s)) fail(-1, `the stream has no message with status ${s}`);
if (!expected.some((e) => e.missingSlices > 0)) fail(-1, 'the stream has no frame with a missing slice');
console.log(`${stream.length} messages, ${decoded} frames decoded identically, ${failed} failures`);
process.exit(failed ? 1 : 0);
