// SPDX-License-Identifier: LGPL-2.1-or-later
// The page's logic without a browser: camera input, the request loop's
// latency reports, the session's reconnects and key-frame requests, the URL
// rules.  node page_logic_test.mjs
import assert from 'node:assert/strict';
import { test } from 'node:test';
import { OrbitCamera, viewAxes } from '../../web/camera.js';
import { FRAME_REQUEST_SIZE, requestEcho, REQUEST_CAMERA, REQUEST_LATENCY_REPORT } from '../../web/frame_request.js';
import { RequestLoop } from '../../web/request_loop.js';
import { Session } from '../../web/session.js';
import { Stats } from '../../web/stats.js';
import { socketUrl, volumeName, withoutLogin } from '../../web/viewer.js';

// The fields of an encoded request, read back independently of the writer.
function parse(bytes) {
  const v = new DataView(bytes.buffer, bytes.byteOffset, bytes.byteLength);
  return {
    size: bytes.length, client: v.getUint32(8, true), sequence: v.getUint32(12, true),
    azimuth: v.getFloat64(16, true), elevation: v.getFloat64(24, true), distance: v.getFloat64(32, true),
    flags: v.getUint32(52, true), answered: v.getUint32(88, true), latencyUs: v.getUint32(92, true),
    focal: [v.getFloat64(96, true), v.getFloat64(104, true), v.getFloat64(112, true)],
  };
}

test('drag, wheel and keys move the camera within the request ranges', () => {
  const c = new OrbitCamera();
  assert.equal(c.rotate(0, 0), false);
  assert.ok(c.rotate(-100, 0));
  assert.equal(c.azimuth, 70);  // dragging left turns the other way round
  c.rotate(0, 10000);
  assert.ok(c.elevation <= 89.9 && c.elevation > 89);
  for (let i = 0; i < 2000; ++i) c.rotate(37, 0);
  assert.ok(c.azimuth > -180 && c.azimuth <= 180);
  const d = c.distance;
  c.zoom(100);
  assert.ok(c.distance > d);
  for (let i = 0; i < 1000; ++i) c.zoom(-1000);
  assert.equal(c.distance, 0.01);
  const v = c.version, az = c.azimuth;
  assert.ok(c.key('ArrowRight'));
  assert.equal(c.version, v + 1);
  assert.ok(Math.abs(((c.azimuth - az + 540) % 360) - 180 + 5) < 1e-9);  // 5 degrees
  assert.ok(c.key('ArrowUp', true));
  assert.ok(c.focal[1] > 0);
  assert.equal(c.key('a'), false);
});

const dot = (a, b) => a[0] * b[0] + a[1] * b[1] + a[2] * b[2];

test('the view axes are camera_frame()\'s', () => {
  const near = (a, b) => a.every((v, i) => Math.abs(v - b[i]) < 1e-12);
  let a = viewAxes(0, 0);
  assert.ok(near(a.right, [1, 0, 0]) && near(a.up, [0, 1, 0]));
  a = viewAxes(90, 0);
  assert.ok(Math.abs(a.right[2] + 1) < 1e-12 && Math.abs(a.right[0]) < 1e-12);
  for (const [az, el] of [[30, 20], [-123, 80], [200, -89.9]]) {
    const { right, up } = viewAxes(az, el);
    const e = (Math.min(89.5, Math.max(-89.5, el)) * Math.PI) / 180, z = (az * Math.PI) / 180;
    const forward = [-Math.cos(e) * Math.sin(z), -Math.sin(e), -Math.cos(e) * Math.cos(z)];
    assert.ok(Math.abs(dot(right, forward)) < 1e-12 && Math.abs(dot(up, forward)) < 1e-12);
    assert.ok(Math.abs(dot(right, up)) < 1e-12 && Math.abs(dot(up, up) - 1) < 1e-12);
    assert.equal(right[1], 0);  // the horizon stays level
    assert.ok(up[1] > 0);
  }
});

test('a shift-drag pans: the focal point moves in the view plane against the pointer', () => {
  const c = new OrbitCamera({ azimuth: 0, elevation: 0, distance: 2 });
  const perPixel = (2 * 2 * Math.tan((35 * Math.PI) / 360)) / 100;
  assert.ok(c.pan(10, 0, 100));
  assert.ok(Math.abs(c.focal[0] + 10 * perPixel) < 1e-12);
  assert.ok(c.pan(0, -20, 100));  // up the screen: the volume follows, the focal point goes down
  assert.ok(Math.abs(c.focal[1] + 20 * perPixel) < 1e-12);
  assert.equal(c.focal[2], 0);
  // At another azimuth the focal point stays off the view direction.
  const d = new OrbitCamera({ azimuth: 30, elevation: 20 });
  d.pan(-37, 12, 360);
  const { right, up } = viewAxes(30, 20);
  const offRight = dot(d.focal, right), offUp = dot(d.focal, up);
  assert.ok(Math.abs(Math.hypot(...d.focal) - Math.hypot(offRight, offUp)) < 1e-12);
  // Each component stays within the request's bound.
  for (let i = 0; i < 1000; ++i) d.pan(-1000, 0, 10);
  assert.ok(d.focal.every((v) => Math.abs(v) <= 10));
  const v = d.version;
  assert.equal(d.pan(0, 0, 10), false);
  assert.equal(d.version, v);
});

test('requests follow the camera and carry the latency of the answered one', () => {
  const sent = [];
  const loop = new RequestLoop(0xdeadbeef, (b) => sent.push(parse(b)));
  const c = new OrbitCamera();
  assert.ok(loop.flush(c, 0));
  assert.equal(loop.flush(c, 1), null);  // nothing changed
  c.rotate(10, 0);
  loop.flush(c, 10);
  c.rotate(10, 0);
  loop.flush(c, 20);
  assert.equal(sent.length, 3);
  assert.deepEqual(sent.map((s) => s.sequence), [1, 2, 3]);
  assert.ok(sent.every((s) => s.size === FRAME_REQUEST_SIZE && s.client === 0xdeadbeef && s.flags === REQUEST_CAMERA));
  assert.equal(sent[2].azimuth, c.azimuth);
  assert.deepEqual(sent[2].focal, [0, 0, 0]);
  // A frame answering request 2, decoded at 52 ms: 42 ms after it was sent.
  assert.equal(loop.frameDecoded(requestEcho(0xdeadbeef, 2), 52), 42);
  assert.ok(Number.isNaN(loop.frameDecoded(requestEcho(0xdeadbeef, 2), 60)));  // its refinement
  assert.ok(Number.isNaN(loop.frameDecoded(12345, 60)));                        // someone else's
  assert.ok(Number.isNaN(loop.frameDecoded(requestEcho(0xdeadbeef, 1), 61)));  // older than the answered one
  c.rotate(0, 5);
  loop.flush(c, 70);
  const r = sent[3];
  assert.equal(r.flags, REQUEST_CAMERA | REQUEST_LATENCY_REPORT);
  assert.equal(r.answered, 2);
  assert.equal(r.latencyUs, 42000);
  c.pan(5, 5, 100);
  loop.flush(c, 75);
  assert.deepEqual(sent[4].focal, c.focal);
  assert.ok(c.focal.some((v) => v !== 0));
  loop.resend();  // a new session: the camera again, the report still
  loop.flush(c, 80);
  assert.equal(sent.length, 6);
  assert.equal(sent[5].answered, 2);
});

class FakeSocket {
  static all = [];
  constructor(url) {
    this.url = url;
    this.readyState = 0;
    this.sent = [];
    FakeSocket.all.push(this);
  }
  send(m) { this.sent.push(m); }
  close() { this.readyState = 3; this.onclose?.(); }
  open() { this.readyState = 1; this.onopen(); }
  drop() { this.readyState = 3; this.onclose(); }
}

test('the session asks for a key frame on every connection and reconnects with back-off', () => {
  const timers = [], frames = [], texts = [];
  const s = new Session('ws://h/ws/x', {
    onFrame: (b) => frames.push(b), onText: (m) => texts.push(m),
  }, { WebSocketImpl: FakeSocket, now: () => 5, setTimer: (f, ms) => timers.push([f, ms]) });
  s.connect();
  const a = FakeSocket.all.at(-1);
  assert.equal(s.send(new Uint8Array(96)), false);  // not open yet
  a.open();
  assert.deepEqual(a.sent, ['{"type":"key-frame"}']);
  assert.ok(s.send(new Uint8Array(96)));
  a.onmessage({ data: new Uint8Array([1, 2, 3]).buffer });
  a.onmessage({ data: '{"type":"stats","bandwidth_bps":1000}' });
  a.onmessage({ data: 'not json' });
  a.onmessage({ data: '{"no":"type"}' });
  assert.deepEqual(Array.from(frames[0]), [1, 2, 3]);
  assert.equal(texts.length, 1);
  assert.equal(s.textIgnored, 2);
  a.drop();
  assert.equal(timers.at(-1)[1], 500);
  timers.at(-1)[0]();
  FakeSocket.all.at(-1).drop();
  assert.equal(timers.at(-1)[1], 1000);
  timers.at(-1)[0]();
  const b = FakeSocket.all.at(-1);
  b.open();
  assert.deepEqual(b.sent, ['{"type":"key-frame"}']);
  b.drop();
  assert.equal(timers.at(-1)[1], 500);  // back-off starts again after a good connection
  s.close();
  timers.at(-1)[0]();
  assert.equal(FakeSocket.all.at(-1), b);  // closed: no new socket
});

test('stats', () => {
  const st = new Stats();
  st.received(1000, 0);
  st.received(1500, 1000);
  assert.equal(st.bandwidth(1000), (2500 * 8) / 2);
  assert.equal(st.bandwidth(2500), (1500 * 8) / 2);
  st.decoded({ quality: 75, width: 4, height: 2 }, 100);
  st.decoded({ quality: 80, width: 4, height: 2 }, 200);
  assert.equal(st.fps(300), 2);
  assert.equal(st.fps(1150), 1);
  st.latency(10);
  st.latency(NaN);
  st.latency(30);
  assert.equal(st.meanLatency(), 20);
  assert.equal(st.lines(1150).length, 5);
});

test('page URLs', () => {
  const loc = (href) => new URL(href);
  assert.equal(volumeName(loc('http://h:8080/view/supernova')), 'supernova');
  assert.equal(socketUrl(loc('http://h:8080/view/supernova')), 'ws://h:8080/ws/supernova');
  assert.equal(socketUrl(loc('https://h/view/a%20b?x=1')), 'wss://h/ws/a%20b');
  assert.equal(socketUrl(loc('http://h/web/index.html?volume=v&ws=ws://127.0.0.1:9/feed')), 'ws://127.0.0.1:9/feed');
  // A login in the page's URL stays out of the URLs the page fetches (Firefox refuses them).
  assert.equal(socketUrl(loc('http://alice:pw@h:8080/view/v')), 'ws://h:8080/ws/v');
  assert.equal(socketUrl(loc('http://alice:pw@h/view/v?ws=/feed')), 'http://h/feed');
  assert.equal(withoutLogin('balance_decoder.wasm', 'http://alice:pw@h:8080/web/viewer.js'),
               'http://h:8080/web/balance_decoder.wasm');
});
