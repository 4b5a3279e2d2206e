// SPDX-License-Identifier: LGPL-2.1-or-later
// The page in a real browser: Debian's Chromium or Firefox ESR, headless,
// driven by puppeteer-core (browsers.mjs: BALANCE_BROWSER picks which).  A
// fake feed (feed_server.mjs) replays web-codec-fixture's stream; after each
// message the canvas must hold exactly what codec/'s native Decoder made of it (read back with getImageData), a
// malformed message or a missing reference must bring a key-frame request, a
// drag must send frame requests with a new camera, a shift-drag requests
// with a focal point moved in the view plane, and a dropped socket a
// reconnect with a key-frame request.
//   node browser_test.mjs FIXTURE_EXE WASM WORKDIR
// BALANCE_BROWSER_SCREENSHOT=FILE.png keeps a screenshot of the page at the end.
// Exit 77 (skipped) without the browser or puppeteer-core (tools/deps.sh
// installs them).
import { execFileSync } from 'node:child_process';
import { mkdtempSync, rmSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';
import { browserUnderTest, launchBrowser } from './browsers.mjs';
import { startServer } from './feed_server.mjs';
import { readExpected, readStream } from './recording.mjs';

const here = dirname(fileURLToPath(import.meta.url));
const target = await browserUnderTest();

const [fixture, wasm, dir] = process.argv.slice(2);
const streamPath = join(dir, 'web-browser-stream.bin'), expectedPath = join(dir, 'web-browser-expected.bin');
execFileSync(fixture, [streamPath, expectedPath], { stdio: ['ignore', 'ignore', 'inherit'] });
const stream = readStream(streamPath), expected = readExpected(expectedPath);

let failed = 0;
const fail = (what) => {
  console.error('FAIL: ' + what);
  failed += 1;
};
const server = await startServer({ webDir: join(here, '..', '..', 'web'), wasmPath: wasm });
const profile = mkdtempSync(join(tmpdir(), `balance-${target.name}-`));
const browser = await launchBrowser(target, profile);
const waitFor = async (what, f, ms = 10000) => {
  for (const t0 = Date.now(); Date.now() - t0 < ms;) {
    if (await f()) return true;
    await new Promise((ok) => setTimeout(ok, 20));
  }
  fail('timed out waiting for ' + what);
  return false;
};
try {
  const page = await browser.newPage();
  const logs = [];
  page.on('console', (m) => logs.push(m.text()));
  page.on('pageerror', (e) => logs.push('page error: ' + e.message));
  await page.setViewport({ width: 400, height: 300 });
  await page.goto(`${server.url}/view/test`);
  const taken = [];
  let peer = await server.nextPeer(taken);
  taken.push(peer);
  await waitFor('the key-frame request', () => peer.texts.includes('{"type":"key-frame"}'));

  const viewer = (f) => page.evaluate(f);
  const canvasPixels = () => page.evaluate(() => {
    const c = document.getElementById('view');
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let s = '';
    for (let i = 0; i < d.length; i += 0x8000) s += String.fromCharCode.apply(null, d.subarray(i, i + 0x8000));
    return { width: c.width, height: c.height, data: btoa(s) };
  });

  let matched = 0;
  for (let i = 0; i < stream.length; ++i) {
    const before = await viewer(() => ({ frames: balanceViewer.state.frames, errors: balanceViewer.stats.decodeErrors }));
    peer.send(stream[i]);
    const want = expected[i];
    if (want.status !== 'ok') {
      await waitFor(`message ${i} to count as an error`, async () =>
        (await viewer(() => balanceViewer.stats.decodeErrors)) > before.errors);
      continue;
    }
    await waitFor(`message ${i} to be shown`, async () => (await viewer(() => balanceViewer.state.frames)) > before.frames);
    const got = await canvasPixels();
    const bytes = Buffer.from(got.data, 'base64');
    if (got.width !== want.width || got.height !== want.height) fail(`message ${i}: canvas ${got.width}x${got.height}`);
    else if (Buffer.compare(bytes, Buffer.from(want.rgba)) !== 0) {
      let n = 0;
      for (let j = 0; j < bytes.length; ++j) n += bytes[j] !== want.rgba[j];
      fail(`message ${i}: ${n} canvas bytes differ from the native decode`);
    } else matched += 1;
  }
  const keyAsks = peer.texts.filter((t) => t === '{"type":"key-frame"}').length;
  if (keyAsks < 2) fail(`${keyAsks} key-frame requests: none after the bad messages`);

  // A drag sends requests with the new camera.
  const n0 = peer.binaries.length;
  await page.mouse.move(200, 150);
  await page.mouse.down();
  for (let k = 1; k <= 5; ++k) {
    await page.mouse.move(200 - 20 * k, 150);
    await new Promise((ok) => setTimeout(ok, 40));
  }
  await page.mouse.up();
  await waitFor('frame requests after a drag', () => peer.binaries.length > n0);
  const request = () => {
    const last = peer.binaries.at(-1);
    const v = new DataView(last.buffer, last.byteOffset, last.byteLength);
    if (last.length !== 120 || Buffer.from(last.subarray(0, 4)).toString() !== 'BLRQ' || v.getUint16(4, true) !== 3) {
      fail('a request that is not a version-3 frame request');
      return null;
    }
    return { azimuth: v.getFloat64(16, true), focal: [96, 104, 112].map((o) => v.getFloat64(o, true)) };
  };
  const dragged = request();
  if (dragged && !(dragged.azimuth > 30)) fail(`azimuth ${dragged.azimuth} after a drag to the left`);
  if (dragged && dragged.focal.some((c) => c !== 0)) fail(`a plain drag moved the focal point to ${dragged.focal}`);

  // A shift-drag pans: the focal point moves, the azimuth stays.
  const n1 = peer.binaries.length;
  await page.keyboard.down('Shift');
  await page.mouse.move(200, 150);
  await page.mouse.down();
  for (let k = 1; k <= 5; ++k) {
    await page.mouse.move(200 + 10 * k, 150 - 5 * k);
    await new Promise((ok) => setTimeout(ok, 40));
  }
  await page.mouse.up();
  await page.keyboard.up('Shift');
  await waitFor('frame requests after a shift-drag', () => peer.binaries.length > n1);
  await new Promise((ok) => setTimeout(ok, 100));  // the last animation frame's request
  const panned = request();
  if (panned) {
    const camera = await viewer(() => ({ focal: balanceViewer.camera.focal, azimuth: balanceViewer.camera.azimuth }));
    if (panned.azimuth !== dragged?.azimuth) fail(`a shift-drag turned the camera (azimuth ${panned.azimuth})`);
    if (!(Math.hypot(...panned.focal) > 0.05)) fail(`a shift-drag left the focal point at ${panned.focal}`);
    if (panned.focal.some((c, i) => c !== camera.focal[i])) fail(`sent focal point ${panned.focal}, page's ${camera.focal}`);
  }

  // A dropped socket: the page reconnects and asks for a key frame again.
  peer.close();
  peer = await Promise.race([server.nextPeer(taken), new Promise((ok) => setTimeout(() => ok(null), 10000))]);
  if (!peer) fail('no reconnect after the socket dropped');
  else {
    taken.push(peer);
    await waitFor('the key-frame request after the reconnect', () => peer.texts.includes('{"type":"key-frame"}'));
    await waitFor('the camera after the reconnect', () => peer.binaries.length > 0);
  }
  if (process.env.BALANCE_BROWSER_SCREENSHOT) {
    peer?.send(stream[0]);
    await new Promise((ok) => setTimeout(ok, 600));  // the overlay's next update
    await page.screenshot({ path: process.env.BALANCE_BROWSER_SCREENSHOT });
  }
  const shown = expected.filter((e) => e.status === 'ok').length;
  console.log(`${target.name}: ${matched} of ${shown} frames on the canvas equal to the native decode, ` +
              `${keyAsks} key-frame requests`);
  if (failed) console.error(logs.join('\n'));
} finally {
  await browser.close();
  await server.close();
  rmSync(profile, { recursive: true, force: true });
}
console.log(`${failed} failures`);
process.exit(failed ? 1 : 0);
