// SPDX-License-Identifier: LGPL-2.1-or-later
// The page's request writer (web/frame_request.js) equals
// control/frame_request.cpp's byte for byte, rejects what it rejects, and
// computes the same request echo:  node frame_request_test.mjs FIXTURE_EXE
import { execFileSync } from 'node:child_process';
import { encodeFrameRequest, requestEcho, RequestError } from '../../web/frame_request.js';

const lines = execFileSync(process.argv[2], { encoding: 'utf8' }).trim().split('\n');
let failed = 0, valid = 0, rejected = 0;
for (const line of lines) {
  const c = JSON.parse(line);
  for (const k of ['azimuth', 'elevation', 'distance', 'fov']) if (c[k] === null) c[k] = NaN;
  c.focal = c.focal.map((v) => (v === null ? NaN : v));
  const echo = requestEcho(c.client_id, c.sequence);
  if (echo !== c.echo) {
    console.error(`${line}: echo ${echo}`);
    failed += 1;
  }
  let hex = null, reject = null;
  try {
    hex = Buffer.from(encodeFrameRequest(c)).toString('hex');
  } catch (e) {
    if (!(e instanceof RequestError)) throw e;
    reject = e.reason;
  }
  if (c.hex !== undefined ? hex !== c.hex : reject !== c.reject) {
    console.error(`${line}\n  page: ${hex ?? 'reject ' + reject}`);
    failed += 1;
  }
  if (c.hex !== undefined) valid += 1;
  else rejected += 1;
}
console.log(`${valid} requests encoded identically, ${rejected} rejected alike, ${failed} failures`);
process.exit(failed || valid < 5 || rejected < 5 ? 1 : 0);
