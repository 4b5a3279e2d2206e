// SPDX-License-Identifier: LGPL-2.1-or-later
// The viewer page's wiring: WebSocket session, WebAssembly decoder, canvas,
// input and overlay (docs/design/web-viewer.md).  Every piece of logic lives
// in a module of its own that runs under node as well; this file only holds
// the DOM.
//
// URL: /view/NAME connects to /ws/NAME on the same host (wss:// under
// https://).  For tests and development, ?ws=URL names another socket and
// ?wasm=URL another decoder module.

import { BalanceDecoder } from './decoder.js';
import { OrbitCamera } from './camera.js';
import { RequestLoop } from './request_loop.js';
import { Session } from './session.js';
import { Stats } from './stats.js';

const kKeyFrameAskMs = 500;  // at most one key-frame request per this interval

export function volumeName(loc) {
  const m = /\/view\/([^/?#]+)/.exec(loc.pathname);
  return m ? decodeURIComponent(m[1]) : new URLSearchParams(loc.search).get('volume') || '';
}

// `ref` resolved against `base` without a login in it.  A page opened as
// http://USER:PASSWORD@HOST/... has the login in its own URL and in
// import.meta.url; Firefox's fetch() refuses such a URL, and no browser needs
// it there: the login the page was opened with is sent for the same origin.
export function withoutLogin(ref, base) {
  const u = new URL(ref, base);
  u.username = '';
  u.password = '';
  return u.href;
}

export function socketUrl(loc) {
  const override = new URLSearchParams(loc.search).get('ws');
  if (override) return withoutLogin(override, loc.href);
  const scheme = loc.protocol === 'https:' ? 'wss:' : 'ws:';
  return `${scheme}//${loc.host}/ws/${encodeURIComponent(volumeName(loc))}`;
}

function randomClientId() {
  const a = new Uint32Array(1);
  do crypto.getRandomValues(a); while (a[0] === 0);
  return a[0];
}

async function main() {
  const canvas = document.getElementById('view');
  const ctx = canvas.getContext('2d');
  const overlay = document.getElementById('overlay');
  const params = new URLSearchParams(location.search);
  const stats = new Stats();
  const camera = new OrbitCamera();
  const state = { frames: 0, lastFrame: null, keyFrameAskedAt: -Infinity, errors: [] };
  document.title = `${volumeName(location) || 'volume'} - balance viewer`;

  const wasm = params.get('wasm');
  const decoder = await BalanceDecoder.create(
    wasm ? withoutLogin(wasm, location.href) : withoutLogin('balance_decoder.wasm', import.meta.url));
  let session = null;
  const loop = new RequestLoop(randomClientId(), (bytes) => session.send(bytes));

  const askKeyFrame = (now) => {
    if (now - state.keyFrameAskedAt < kKeyFrameAskMs) return;
    state.keyFrameAskedAt = now;
    session.requestKeyFrame();
  };

  const onFrame = (bytes, now) => {
    stats.received(bytes.length, now);
    const f = decoder.decode(bytes);
    const done = performance.now();
    if (f.status !== 'ok') {
      stats.decodeErrors += 1;
      state.errors.push(f.status === 'error' ? `${f.kind}: ${f.message}` : f.status);
      if (state.errors.length > 16) state.errors.shift();
      askKeyFrame(done);
      return;
    }
    stats.latency(loop.frameDecoded(f.requestEcho, done));
    if (canvas.width !== f.width || canvas.height !== f.height) {
      canvas.width = f.width;
      canvas.height = f.height;
    }
    ctx.putImageData(new ImageData(new Uint8ClampedArray(f.rgba), f.width, f.height), 0, 0);
    stats.decoded(f, done);
    state.frames += 1;
    state.lastFrame = { frameNumber: f.frameNumber, width: f.width, height: f.height, key: f.key,
                        requestEcho: f.requestEcho, missingSlices: f.missingSlices };
  };

  session = new Session(socketUrl(location), {
    onOpen: () => {
      stats.connected = true;
      loop.resend();  // the new session gets the camera at once
    },
    onFrame,
    onText: (msg) => {
      if (msg.type === 'stats' && Number.isFinite(msg.bandwidth_bps)) stats.serverBandwidth = msg.bandwidth_bps;
    },
    onClose: () => {
      stats.connected = false;
      stats.reconnects += 1;
    },
  });

  // Drag rotates, shift-drag pans, the wheel zooms, arrow keys (shift: pan) and +/- move.
  let drag = null;
  canvas.addEventListener('pointerdown', (e) => {
    drag = { x: e.clientX, y: e.clientY, pan: e.shiftKey };
    canvas.setPointerCapture(e.pointerId);
  });
  canvas.addEventListener('pointermove', (e) => {
    if (!drag) return;
    const dx = e.clientX - drag.x, dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (drag.pan || e.shiftKey) camera.pan(dx, dy, canvas.getBoundingClientRect().height);
    else camera.rotate(dx, dy);
  });
  const endDrag = () => { drag = null; };
  canvas.addEventListener('pointerup', endDrag);
  canvas.addEventListener('pointercancel', endDrag);
  canvas.addEventListener('wheel', (e) => {
    e.preventDefault();
    camera.zoom(e.deltaMode === 1 ? e.deltaY * 16 : e.deltaY);
  }, { passive: false });
  window.addEventListener('keydown', (e) => {
    if (camera.key(e.key, e.shiftKey)) e.preventDefault();
  });

  let overlayAt = 0;
  const tick = (now) => {
    if (session.open) loop.flush(camera, now);
    if (now - overlayAt > 250) {
      overlayAt = now;
      overlay.textContent = stats.lines(now).join('\n');
    }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);

  // For the browser tests and for a look from the console.
  window.balanceViewer = { camera, stats, decoder, session, loop, state };
  session.connect();
}

if (typeof document !== 'undefined') main().catch((e) => {
  const overlay = document.getElementById('overlay');
  if (overlay) overlay.textContent = 'viewer failed: ' + e.message;
  console.error(e);
});
