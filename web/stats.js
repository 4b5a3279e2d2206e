// SPDX-License-Identifier: LGPL-2.1-or-later
// The overlay's figures: latency, frame rate, bandwidth and quality.
//
// Frame rate: decoded frames in the last second.  Bandwidth: the client's own
// estimate, message bytes received in the last kWindowMs over that window (a
// lower bound of the link's rate: it counts what the server chose to send),
// and the server's estimate when a "stats" message brings one
// (docs/design/web-viewer.md).  Latency: request sent to the answering frame
// decoded (request_loop.js), the last value and the mean of the last eight.
// Quality: the JPEG-style quality of the last frame's alpha (quant_tables.h,
// computed by the WebAssembly module).

const kWindowMs = 2000;

export class Stats {
  constructor() {
    this.frames = [];     // decode times (ms)
    this.bytes = [];      // [time, bytes] of received messages
    this.latencies = [];  // ms, the last 8
    this.quality = NaN;
    this.width = 0;
    this.height = 0;
    this.serverBandwidth = NaN;  // bits/s, from the server
    this.decodeErrors = 0;
    this.connected = false;
    this.reconnects = 0;
  }

  _trim(now) {
    while (this.frames.length && now - this.frames[0] > 1000) this.frames.shift();
    while (this.bytes.length && now - this.bytes[0][0] > kWindowMs) this.bytes.shift();
  }

  received(bytes, now) {
    this.bytes.push([now, bytes]);
    this._trim(now);
  }

  decoded(frame, now) {
    this.frames.push(now);
    this.quality = frame.quality;
    this.width = frame.width;
    this.height = frame.height;
    this._trim(now);
  }

  latency(ms) {
    if (!Number.isFinite(ms)) return;
    this.latencies.push(ms);
    if (this.latencies.length > 8) this.latencies.shift();
  }

  fps(now) {
    this._trim(now);
    return this.frames.length;
  }

  // Bits per second received over the window.
  bandwidth(now) {
    this._trim(now);
    let sum = 0;
    for (const [, b] of this.bytes) sum += b;
    return (sum * 8 * 1000) / kWindowMs;
  }

  meanLatency() {
    if (!this.latencies.length) return NaN;
    return this.latencies.reduce((a, b) => a + b, 0) / this.latencies.length;
  }

  // The overlay's lines.
  lines(now) {
    const rate = (bps) => (!Number.isFinite(bps) ? '-' : bps >= 1e6 ? (bps / 1e6).toFixed(2) + ' Mbit/s' : (bps / 1e3).toFixed(0) + ' kbit/s');
    const ms = (v) => (Number.isFinite(v) ? v.toFixed(0) + ' ms' : '-');
    const last = this.latencies.length ? this.latencies[this.latencies.length - 1] : NaN;
    return [
      this.connected ? 'connected' : 'connecting' + (this.reconnects ? ` (retry ${this.reconnects})` : ''),
      `latency ${ms(last)} (mean ${ms(this.meanLatency())})`,
      `${this.fps(now)} fps  ${this.width}x${this.height}`,
      `received ${rate(this.bandwidth(now))}  server estimate ${rate(this.serverBandwidth)}`,
      `quality ${Number.isFinite(this.quality) ? this.quality : '-'}` + (this.decodeErrors ? `  errors ${this.decodeErrors}` : ''),
    ];
  }
}
