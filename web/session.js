// SPDX-License-Identifier: LGPL-2.1-or-later
// The page's WebSocket session (docs/design/web-viewer.md): binary messages in
// are video/x-balance frames, binary messages out are frame requests, text
// messages are small JSON objects ({"type": ...}).  After a dropped socket it
// reconnects (0.5 s, doubling to 8 s) and, like on the first connection, asks
// for a key frame, since the new session's decoder reference is gone.
//
// The WebSocket class is a parameter, so that tests run this under node with a
// fake one.

const kFirstRetryMs = 500, kMaxRetryMs = 8000;

export class Session {
  // handlers: onOpen(), onFrame(Uint8Array, now), onText(object), onClose(retryMs)
  constructor(url, handlers, { WebSocketImpl = globalThis.WebSocket, now = () => performance.now(),
                               setTimer = (f, ms) => setTimeout(f, ms) } = {}) {
    this.url = url;
    this.h = handlers;
    this.WebSocketImpl = WebSocketImpl;
    this.now = now;
    this.setTimer = setTimer;
    this.retryMs = kFirstRetryMs;
    this.ws = null;
    this.closed = false;
    this.connects = 0;
    this.textIgnored = 0;  // malformed or unknown text messages
  }

  connect() {
    if (this.closed) return;
    const ws = new this.WebSocketImpl(this.url);
    ws.binaryType = 'arraybuffer';
    this.ws = ws;
    ws.onopen = () => {
      this.connects += 1;
      this.retryMs = kFirstRetryMs;
      this.sendText({ type: 'key-frame' });
      if (this.h.onOpen) this.h.onOpen();
    };
    ws.onmessage = (ev) => {
      if (typeof ev.data === 'string') {
        let msg = null;
        try {
          msg = JSON.parse(ev.data);
        } catch {
          msg = null;
        }
        if (!msg || typeof msg.type !== 'string') this.textIgnored += 1;
        else if (this.h.onText) this.h.onText(msg);
        return;
      }
      if (this.h.onFrame) this.h.onFrame(new Uint8Array(ev.data), this.now());
    };
    ws.onclose = () => {
      if (this.ws !== ws) return;
      this.ws = null;
      if (this.closed) return;
      const wait = this.retryMs;
      this.retryMs = Math.min(kMaxRetryMs, 2 * this.retryMs);
      if (this.h.onClose) this.h.onClose(wait);
      this.setTimer(() => this.connect(), wait);
    };
    ws.onerror = () => {};  // onclose follows
  }

  get open() { return !!this.ws && this.ws.readyState === 1; }

  // One binary message (a frame request); false when not connected.
  send(bytes) {
    if (!this.open) return false;
    this.ws.send(bytes);
    return true;
  }

  sendText(obj) {
    if (!this.open) return false;
    this.ws.send(JSON.stringify(obj));
    return true;
  }

  // Asks the server for a key frame (after a decoder error or a missing reference).
  requestKeyFrame() { return this.sendText({ type: 'key-frame' }); }

  close() {
    this.closed = true;
    if (this.ws) this.ws.close();
  }
}
