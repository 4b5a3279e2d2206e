// SPDX-License-Identifier: LGPL-2.1-or-later
// The browser test's server on 127.0.0.1: the page's files as the viewer's
// server lays them out (/view/NAME is web/index.html, /web/FILE a file of
// web/, /web/balance_decoder.wasm the built module) and a WebSocket at
// /ws/NAME that the test feeds by hand (RFC 6455, the little of it the test
// needs: the handshake, unfragmented frames, close).
import { createHash } from 'node:crypto';
import { readFileSync } from 'node:fs';
import { createServer } from 'node:http';
import { extname, join } from 'node:path';

const kTypes = { '.html': 'text/html', '.js': 'text/javascript', '.css': 'text/css', '.wasm': 'application/wasm',
                 '.json': 'application/json' };

// One connected page: send(bytes or string), close(), and what it sent.
class Peer {
  constructor(socket) {
    this.socket = socket;
    this.texts = [];
    this.binaries = [];
    this.closed = false;
    this.buf = Buffer.alloc(0);
    socket.on('data', (d) => this._data(d));
    socket.on('close', () => { this.closed = true; });
    socket.on('error', () => { this.closed = true; });
  }

  send(data) {
    const text = typeof data === 'string';
    const payload = text ? Buffer.from(data) : Buffer.from(data.buffer, data.byteOffset, data.byteLength);
    const n = payload.length;
    const head = n < 126 ? Buffer.from([0, n]) : n < 65536 ? Buffer.alloc(4) : Buffer.alloc(10);
    head[0] = 0x80 | (text ? 1 : 2);
    if (n >= 126 && n < 65536) {
      head[1] = 126;
      head.writeUInt16BE(n, 2);
    } else if (n >= 65536) {
      head[1] = 127;
      head.writeBigUInt64BE(BigInt(n), 2);
    }
    this.socket.write(Buffer.concat([head, payload]));
  }

  close() {
    this.socket.end(Buffer.from([0x88, 0]));
    this.socket.destroySoon?.();
  }

  _data(d) {
    this.buf = Buffer.concat([this.buf, d]);
    for (;;) {
      const b = this.buf;
      if (b.length < 2) return;
      let n = b[1] & 0x7f, o = 2;
      if (n === 126) {
        if (b.length < 4) return;
        n = b.readUInt16BE(2);
        o = 4;
      } else if (n === 127) {
        if (b.length < 10) return;
        n = Number(b.readBigUInt64BE(2));
        o = 10;
      }
      if (b.length < o + 4 + n) return;  // client frames are masked
      const mask = b.subarray(o, o + 4), payload = Buffer.from(b.subarray(o + 4, o + 4 + n));
      for (let i = 0; i < n; ++i) payload[i] ^= mask[i & 3];
      this.buf = b.subarray(o + 4 + n);
      const op = b[0] & 0x0f;
      if (op === 1) this.texts.push(payload.toString());
      else if (op === 2) this.binaries.push(new Uint8Array(payload));
      else if (op === 8) this.socket.end();
    }
  }
}

export async function startServer({ webDir, wasmPath }) {
  const peers = [];
  const waiting = [];
  const server = createServer((req, res) => {
    const path = new URL(req.url, 'http://x').pathname;
    let file = null;
    if (/^\/view\/[^/]+$/.test(path)) file = join(webDir, 'index.html');
    else if (path === '/web/balance_decoder.wasm') file = wasmPath;
    else if (/^\/web\/[A-Za-z0-9_.-]+$/.test(path)) file = join(webDir, path.slice(5));
    let body = null;
    try {
      body = file && readFileSync(file);
    } catch {
      body = null;
    }
    if (!body) {
      res.writeHead(404).end();
      return;
    }
    res.writeHead(200, { 'Content-Type': kTypes[extname(file)] || 'application/octet-stream', 'Cache-Control': 'no-store' });
    res.end(body);
  });
  server.on('upgrade', (req, socket) => {
    const key = req.headers['sec-websocket-key'];
    if (!/^\/ws\/[^/]+$/.test(new URL(req.url, 'http://x').pathname) || !key) {
      socket.end('HTTP/1.1 404 Not Found\r\n\r\n');
      return;
    }
    const accept = createHash('sha1').update(key + '258EAFA5-E914-47DA-95CA-C5AB0DC85B11').digest('base64');
    socket.write('HTTP/1.1 101 Switching Protocols\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n' +
                 `Sec-WebSocket-Accept: ${accept}\r\n\r\n`);
    socket.setNoDelay(true);
    const peer = new Peer(socket);
    peers.push(peer);
    while (waiting.length) waiting.shift()(peer);
  });
  await new Promise((ok) => server.listen(0, '127.0.0.1', ok));
  return {
    url: `http://127.0.0.1:${server.address().port}`,
    peers,
    // The next page to connect (or the latest one, if it has not been taken).
    nextPeer: (taken) => new Promise((ok) => {
      const fresh = peers.filter((p) => !taken.includes(p) && !p.closed);
      if (fresh.length) ok(fresh[0]);
      else waiting.push(ok);
    }),
    close: () => new Promise((ok) => {
      for (const p of peers) p.socket.destroy();
      server.close(ok);
    }),
  };
}
