// SPDX-License-Identifier: LGPL-2.1-or-later
// The page from the real server: volray-server --http with a users file,
// Debian's Chromium or Firefox ESR headless (browsers.mjs: BALANCE_BROWSER
// picks which), the login in the URL as a script would give it
// (http://USER:PASSWORD@HOST:PORT/view/NAME).  Frames arrive and decode, the
// canvas holds a non-empty image, a drag changes it (the server rendered the
// new camera), a shift-drag pans it (the volume follows the pointer, so the
// image's lit centre moves with it), a second tab has a view of its own,
// a malformed message from the page is dropped and counted (the server's
// status line) while frames go on, and a wrong password gets 401 and no
// frame.
//   node server_browser_test.mjs VOLRAY_SERVER_EXE
// BALANCE_BROWSER_SCREENSHOT=FILE.png keeps a screenshot of the page,
// BALANCE_SERVER_LOG=FILE the server's stderr.
// Exit 77 (skipped) without the browser or puppeteer-core.
import { spawn } from 'node:child_process';
import { mkdtempSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { browserUnderTest, launchBrowser } from './browsers.mjs';

const target = await browserUnderTest();

let failed = 0;
const fail = (what) => {
  console.error('FAIL: ' + what);
  failed += 1;
};
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
const waitFor = async (what, f, ms = 20000) => {
  for (const t0 = Date.now(); Date.now() - t0 < ms;) {
    if (await f()) return true;
    await sleep(50);
  }
  fail('timed out waiting for ' + what);
  return false;
};

const work = mkdtempSync(join(tmpdir(), 'balance-web-server-'));
const users = join(work, 'users');
writeFileSync(users, 'alice:wonderland\n');
const server = spawn(process.argv[2], ['--address', '127.0.0.1', '--port', '0', '--http', '0', '--users', users,
  '--width', '160', '--height', '96', '--fps', '15', '--status', '1', '--source-options', 'dataset-size=48',
  'supernova'], { stdio: ['ignore', 'ignore', 'pipe'] });
let log = '';
server.stderr.on('data', (d) => { log += d.toString(); });
const lastCount = (name) => {
  const all = [...log.matchAll(new RegExp(name + ' (\\d+)', 'g'))];
  return all.length ? Number(all[all.length - 1][1]) : -1;
};

const profile = mkdtempSync(join(tmpdir(), `balance-${target.name}-`));
let browser = null;
try {
  if (!await waitFor('the server', () => /http:\/\/127\.0\.0\.1:\d+\/view\//.test(log), 10000))
    throw new Error('no server: ' + log);
  const port = /http:\/\/127\.0\.0\.1:(\d+)\/view\//.exec(log)[1];
  const url = (login) => `http://${login}@127.0.0.1:${port}/view/supernova`;
  browser = await launchBrowser(target, profile);
  const open = async (login) => {
    const page = await browser.newPage();
    page.logs = [];
    page.on('console', (m) => page.logs.push(m.text()));
    page.on('pageerror', (e) => page.logs.push('page error: ' + e.message));
    await page.setViewport({ width: 320, height: 240 });
    page.response = await page.goto(url(login));
    return page;
  };
  const frames = (page) => page.evaluate(() => (window.balanceViewer ? window.balanceViewer.state.frames : 0));
  const pixels = (page) => page.evaluate(() => {
    const c = document.getElementById('view');
    return Array.from(c.getContext('2d').getImageData(0, 0, c.width, c.height).data);
  });
  const lit = (p) => {
    let n = 0;
    for (let i = 0; i < p.length; i += 4) if (p[i] + p[i + 1] + p[i + 2] > 30) n += 1;
    return n / (p.length / 4);
  };
  // The brightness-weighted centre of the canvas, in its pixels.
  const centre = (p, width) => {
    let x = 0, y = 0, w = 0;
    for (let i = 0; i < p.length; i += 4) {
      const v = p[i] + p[i + 1] + p[i + 2];
      x += v * ((i / 4) % width);
      y += v * Math.floor(i / 4 / width);
      w += v;
    }
    return [x / w, y / w];
  };
  const diff = (a, b) => {
    if (a.length !== b.length) return Infinity;
    let s = 0;
    for (let i = 0; i < a.length; i += 1) s += Math.abs(a[i] - b[i]);
    return s / a.length;
  };
  // Frames decoded after the newest `n` settle the view.
  const settle = async (page, n = 8) => {
    const from = await frames(page);
    await waitFor(`${n} more frames`, async () => (await frames(page)) >= from + n);
  };

  const opened = Date.now();
  const page = await open('alice:wonderland');
  if (page.response.status() !== 200) fail(`the page: HTTP ${page.response.status()}`);
  await waitFor('a frame', async () => (await frames(page)) > 0);
  const firstFrameMs = Date.now() - opened;  // printed, not asserted
  await waitFor('frames', async () => (await frames(page)) > 3);
  await settle(page);
  const size = await page.evaluate(() => [document.getElementById('view').width, document.getElementById('view').height]);
  if (size[0] !== 160 || size[1] !== 96) fail(`canvas ${size}, not the frames' 160x96`);
  const before = await pixels(page);
  if (lit(before) < 0.02) fail(`the canvas is empty (${(100 * lit(before)).toFixed(1)} % lit)`);
  const errors = await page.evaluate(() => window.balanceViewer.stats.decodeErrors);
  if (errors !== 0) fail(`${errors} frames did not decode`);

  // A drag: the server renders the new camera.
  const box = await (await page.$('#view')).boundingBox();
  const cx = box.x + box.width / 2, cy = box.y + box.height / 2;
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  for (let k = 1; k <= 10; k += 1) {
    await page.mouse.move(cx - 15 * k, cy);
    await sleep(20);
  }
  await page.mouse.up();
  const azimuth = await page.evaluate(() => window.balanceViewer.camera.azimuth);
  await sleep(300);
  await settle(page);
  const after = await pixels(page);
  const moved = diff(before, after);
  if (!(moved > 1)) fail(`a drag (azimuth ${azimuth}) left the image as it was (mean difference ${moved})`);
  const latency = await page.evaluate(() => window.balanceViewer.stats.latencies?.length ?? null);

  // A shift-drag 40 canvas pixels right: the server renders the moved focal
  // point, and the volume follows the pointer.
  const scale = size[0] / box.width;  // canvas pixels per page pixel
  const c0 = centre(after, size[0]);
  await page.keyboard.down('Shift');
  await page.mouse.move(cx, cy);
  await page.mouse.down();
  for (let k = 1; k <= 8; k += 1) {
    await page.mouse.move(cx + (5 * k) / scale, cy);
    await sleep(20);
  }
  await page.mouse.up();
  await page.keyboard.up('Shift');
  const focal = await page.evaluate(() => window.balanceViewer.camera.focal);
  await sleep(300);
  await settle(page);
  const panned = await pixels(page);
  const c1 = centre(panned, size[0]);
  const pan = diff(after, panned);
  if (!(pan > 1)) fail(`a shift-drag (focal point ${focal}) left the image as it was (mean difference ${pan})`);
  // The lit centre is no point of the volume: it moves with it only roughly
  // (perspective, parts leaving the view), so half the drag is asked for.
  if (!(c1[0] - c0[0] > 20 && Math.abs(c1[1] - c0[1]) < 10))
    fail(`a shift-drag 40 pixels right moved the image's centre from ${c0} to ${c1}`);

  // A second tab: a session of its own, at the default camera.
  const second = await open('alice:wonderland');
  await waitFor('frames in the second tab', async () => (await frames(second)) > 3);
  await settle(second);
  const other = diff(await pixels(second), await pixels(page));
  if (!(other > 1)) fail(`two tabs, one view (mean difference ${other})`);
  await waitFor('two sessions in the status line', () => / 2 media/.test(log.slice(-400)), 5000);

  // A malformed request from the page: dropped, counted, frames go on.
  const dropped = lastCount('page messages dropped');
  await page.evaluate(() => window.balanceViewer.session.send(new Uint8Array([1, 2, 3, 4])));
  await waitFor('the dropped message in the status line', () => lastCount('page messages dropped') > dropped, 5000);
  await settle(page, 3);

  if (process.env.BALANCE_BROWSER_SCREENSHOT) await page.screenshot({ path: process.env.BALANCE_BROWSER_SCREENSHOT });

  // A wrong password: 401, no page, no frame.  The browser answers the
  // challenge once with it (page.authenticate: no prompt to wait on, which
  // Firefox would show for a wrong login in the URL) and then gives up
  // (Chromium: net::ERR_INVALID_AUTH_CREDENTIALS) or shows the 401.
  const ctx = await browser.createBrowserContext();
  const intruder = await ctx.newPage();
  await intruder.authenticate({ username: 'alice', password: 'guess' });
  let status = 'refused';
  try {
    status = (await intruder.goto(`http://127.0.0.1:${port}/view/supernova`)).status();
  } catch (e) {
    if (!/ERR_INVALID_AUTH_CREDENTIALS/.test(e.message)) throw e;
  }
  if (status !== 'refused' && status !== 401) fail(`a wrong password: HTTP ${status}`);
  await sleep(1000);
  if ((await frames(intruder)) !== 0) fail('a wrong password got frames');
  await ctx.close();

  for (const p of [page, second])
    for (const l of p.logs) if (/error|fail/i.test(l)) console.log('page: ' + l);
  await second.close();
  await page.close();
  console.log(`${target.name}: first frame ${firstFrameMs} ms after opening the page; drag difference ` +
              `${moved.toFixed(1)}, pan moved the centre ${(c1[0] - c0[0]).toFixed(1)} pixels, tabs ${other.toFixed(1)}` +
              (latency === null ? '' : `, latencies ${latency}`));
} catch (e) {
  fail(e.stack || String(e));
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');
  await new Promise((ok) => { if (server.exitCode !== null) ok(); else server.on('exit', ok); });
  if (server.exitCode !== 0 && server.signalCode === null && server.exitCode !== null && server.exitCode !== 0)
    fail(`volray-server exited with ${server.exitCode}`);
  rmSync(profile, { recursive: true, force: true });
  rmSync(work, { recursive: true, force: true });
}
if (process.env.BALANCE_SERVER_LOG) writeFileSync(process.env.BALANCE_SERVER_LOG, log);
if (failed) console.error(log.split('\n').slice(-20).join('\n'));
console.log(failed ? `${failed} failed` : 'ok');
process.exit(failed ? 1 : 0);
