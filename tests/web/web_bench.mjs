// SPDX-License-Identifier: LGPL-2.1-or-later
// web-bench: the browser viewer measured as tools/rtsp-bench measures an RTSP
// client, so that the two compare: volray-server --http (no login, this
// machine) and one page in headless Chromium or Firefox (browsers.mjs), its
// camera turned on an orbit (azimuth +4 degrees every --interval ms, set on
// the page's camera, which sends one request per change) for --seconds.
// Printed: the time from page.goto() to the first frame drawn; the requests
// sent, the share answered within the target latency T (request sent to the
// first frame decoded that answers it; a request overtaken by a newer one
// before it was answered counts as missed, as in rtsp-bench); the frames per
// second; and the MS-SSIM (web-ms-ssim) of every third answering frame, up to
// --samples, read back from the canvas, against the same view rendered to
// level 7 by gst-launch-1.0 volraysrc.  A bench, not a test: run it alone.
//
//   node tests/web/web_bench.mjs --server build/tools/volray-server/volray-server \
//       --ms-ssim build/web/web-ms-ssim [--seconds 20] [--width 384 --height 224] [--latency 200]
//       [--interval 150] [--samples 8] [--dataset supernova --dataset-size 64]
// GST_PLUGIN_PATH must name build/gst for the references.
import { execFileSync, spawn } from 'node:child_process';
import { mkdtempSync, readFileSync, rmSync, writeFileSync } from 'node:fs';
import { tmpdir } from 'node:os';
import { join } from 'node:path';
import { parseArgs } from 'node:util';
import { browserUnderTest, launchBrowser } from './browsers.mjs';

const { values: o } = parseArgs({
  options: {
    server: { type: 'string', default: 'build/tools/volray-server/volray-server' },
    'ms-ssim': { type: 'string', default: 'build/web/web-ms-ssim' },
    seconds: { type: 'string', default: '20' }, width: { type: 'string', default: '384' },
    height: { type: 'string', default: '224' }, latency: { type: 'string', default: '200' },
    interval: { type: 'string', default: '150' }, samples: { type: 'string', default: '8' },
    dataset: { type: 'string', default: 'supernova' }, 'dataset-size': { type: 'string', default: '64' },
    fps: { type: 'string', default: '30' },
  },
});
const W = Number(o.width), H = Number(o.height), T = Number(o.latency), samplesWanted = Number(o.samples);
const sleep = (ms) => new Promise((ok) => setTimeout(ok, ms));
const target = await browserUnderTest();

const work = mkdtempSync(join(tmpdir(), 'balance-web-bench-'));
const server = spawn(o.server, ['--address', '127.0.0.1', '--port', '0', '--http', '0', '--width', o.width,
  '--height', o.height, '--fps', o.fps, '--latency', o.latency, '--status', '0', '--source-options',
  `dataset-size=${o['dataset-size']}`, `vol=dataset:${o.dataset}`], { stdio: ['ignore', 'ignore', 'pipe'] });
let log = '';
server.stderr.on('data', (d) => { log += d.toString(); });
let browser = null;
try {
  for (let i = 0; i < 200 && !/http:\/\/127\.0\.0\.1:\d+\/view\//.test(log); ++i) await sleep(50);
  const port = /http:\/\/127\.0\.0\.1:(\d+)\/view\//.exec(log)?.[1];
  if (!port) throw new Error('no server: ' + log);
  browser = await launchBrowser(target, join(work, 'profile'));
  const page = await browser.newPage();
  await page.setViewport({ width: W + 40, height: H + 40 });
  // Before the page's scripts: keep the image of a drawn frame when asked to.
  await page.evaluateOnNewDocument(() => {
    const put = CanvasRenderingContext2D.prototype.putImageData;
    window.benchCapture = { wanted: false, images: [] };
    CanvasRenderingContext2D.prototype.putImageData = function (img, ...rest) {
      if (window.benchCapture.wanted) {
        window.benchCapture.wanted = false;
        const d = img.data;  // base64: a JSON array of numbers is slow to hand over
        let bin = '';
        for (let i = 0; i < d.length; i += 0x8000) bin += String.fromCharCode.apply(null, d.subarray(i, i + 0x8000));
        window.benchCapture.images.at(-1).rgba = btoa(bin);
      }
      return put.call(this, img, ...rest);
    };
  });
  const opened = Date.now();
  await page.goto(`http://127.0.0.1:${port}/view/vol`);
  for (let i = 0; i < 1200; ++i) {
    if (await page.evaluate(() => (window.balanceViewer?.state.frames ?? 0) > 0)) break;
    await sleep(25);
  }
  const firstFrameMs = Date.now() - opened;
  // The measurement: every request's camera, every answer's latency.
  await page.evaluate((samples) => {
    const v = window.balanceViewer, cap = window.benchCapture;
    const cameras = new Map();
    v.bench = { sent0: v.loop.sent, frames0: v.state.frames, answers: [], seen: 0 };
    const flush = v.loop.flush.bind(v.loop), decoded = v.loop.frameDecoded.bind(v.loop);
    v.loop.flush = (camera, now) => {
      const r = flush(camera, now);
      if (r) cameras.set(r.sequence, camera.requestFields());
      return r;
    };
    v.loop.frameDecoded = (echo, now) => {
      const ms = decoded(echo, now);
      const camera = Number.isFinite(ms) ? cameras.get(v.loop.report.sequence) : undefined;
      if (camera) {  // an answer to a request of the measurement
        v.bench.answers.push(ms);
        if (v.bench.seen++ % 3 === 2 && cap.images.length < 2 * samples) {
          cap.images.push({ camera });
          cap.wanted = true;
        }
      }
      return ms;
    };
  }, samplesWanted);
  const t0 = Date.now();
  while (Date.now() - t0 < Number(o.seconds) * 1000) {
    await page.evaluate(() => {
      const c = window.balanceViewer.camera;
      c.azimuth = (c.azimuth + 4) % 360;
      c.version += 1;
    });
    await sleep(Number(o.interval));
  }
  await sleep(2 * T);  // the last requests' answers
  const wall = (Date.now() - t0) / 1000;
  const stamp = (what) => process.env.BENCH_VERBOSE && console.error(`${((Date.now() - t0) / 1000).toFixed(1)} s: ${what}`);
  const r = await page.evaluate(() => {
    const v = window.balanceViewer;
    return { sent: v.loop.sent - v.bench.sent0, frames: v.state.frames - v.bench.frames0, answers: v.bench.answers,
             images: window.benchCapture.images.filter((i) => i.rgba) };
  });
  stamp('measured');
  await browser.close();
  browser = null;
  stamp('browser closed');
  // Score the kept frames against the full-quality views.
  const scores = [];
  const step = Math.max(1, Math.floor(r.images.length / samplesWanted));
  for (let k = 0; k < r.images.length && scores.length < samplesWanted; k += step) {
    const { camera, rgba } = r.images[k];
    const a = join(work, 'a.rgba'), b = join(work, 'b.rgb');
    writeFileSync(a, Buffer.from(rgba, 'base64'));
    execFileSync('gst-launch-1.0', ['-q', 'volraysrc', `dataset=${o.dataset}`, `dataset-size=${o['dataset-size']}`,
      'frame-time=0', 'num-buffers=1', `azimuth=${camera.azimuth}`, `elevation=${camera.elevation}`,
      `distance=${camera.distance}`, `fov=${camera.fov}`, `focal-point=${camera.focal.join(',')}`, '!',
      `video/x-raw,format=RGBA,width=${W},height=${H}`, '!', 'videoconvert', '!', 'video/x-raw,format=RGB', '!',
      'filesink', `location=${b}`], { stdio: ['ignore', 'ignore', 'inherit'] });
    scores.push(Number(execFileSync(o['ms-ssim'], [String(W), String(H), a, b], { encoding: 'utf8' })));
    stamp(`reference ${scores.length}`);
  }
  const within = r.answers.filter((ms) => ms <= T).length;
  const sorted = r.answers.slice().sort((x, y) => x - y);
  const median = sorted.length ? sorted[Math.floor(sorted.length / 2)] : NaN;
  const msssim = scores.length ? scores.reduce((s, x) => s + x, 0) / scores.length : NaN;
  const out = { browser: target.name, first_frame_ms: firstFrameMs, sent: r.sent, answered: r.answers.length, within,
                share_within: r.sent ? within / r.sent : 0, fps: r.frames / wall, latency_median_ms: median,
                ms_ssim: msssim, scored: scores.length };
  console.log(JSON.stringify(out));
} finally {
  if (browser) await browser.close();
  server.kill('SIGTERM');
  await new Promise((ok) => { if (server.exitCode !== null) ok(); else server.on('exit', ok); });
  rmSync(work, { recursive: true, force: true });
}
