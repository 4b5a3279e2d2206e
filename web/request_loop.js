// SPDX-License-Identifier: LGPL-2.1-or-later
// What the page sends back on its socket: frame requests for the camera, and
// the latency reports that close the server's latency loop (frame_request.h:
// "the client's measured latency of it: request sent to the answering frame
// decoded").
//
// As volraynav does it: each request carries the whole camera and the next
// sequence number; its echo (requestEcho()) is remembered with the time it was
// sent.  The first decoded frame whose header echoes one of them answers that
// request (later frames with the same echo are its refinements): the latency
// is now minus then, and every request after it carries the latest such
// report (bit 3, answered sequence and latency).  A request is sent when the
// camera changed, at most one per flush(), which viewer.js calls once per
// animation frame, so a fast drag sends one request a display frame.

import {
  defaultFrameRequest, encodeFrameRequest, MAX_REPORTED_LATENCY_US, requestEcho,
  REQUEST_CAMERA, REQUEST_LATENCY_REPORT,
} from './frame_request.js';

const kPendingLimit = 256;  // requests remembered for their echo

export class RequestLoop {
  // clientId: nonzero 32-bit, random per page; send(bytes) puts one message on the socket.
  constructor(clientId, send) {
    if (!(clientId > 0 && clientId <= 0xffffffff)) throw new Error('client id must be a nonzero 32-bit number');
    this.clientId = clientId >>> 0;
    this.send = send;
    this.sequence = 0;
    this.pending = new Map();  // echo -> { sequence, sentAt }
    this.report = null;        // { sequence, latencyUs }: the latest answered request
    this.lastEcho = 0;
    this.sentVersion = -1;     // camera.version last sent
    this.lastLatencyMs = NaN;
    this.sent = 0;
  }

  // After a reconnect: the new session has seen none of this camera.
  resend() {
    this.sentVersion = -1;
    this.lastEcho = 0;
  }

  // A frame decoded at `now` (ms) with this request echo; returns the
  // latency in ms when it answers one of this page's requests, else NaN.
  frameDecoded(echo, now) {
    if (!echo || echo === this.lastEcho) return NaN;  // none, or a refinement of an answered frame
    const p = this.pending.get(echo);
    if (!p) return NaN;
    this.lastEcho = echo;
    // Requests older than the answered one will not be answered any more.
    for (const [e, q] of this.pending) if (q.sequence <= p.sequence) this.pending.delete(e);
    const ms = Math.max(0, now - p.sentAt);
    this.report = { sequence: p.sequence, latencyUs: Math.min(MAX_REPORTED_LATENCY_US, Math.round(ms * 1000)) };
    this.lastLatencyMs = ms;
    return ms;
  }

  // Sends one request if the camera changed; returns it (or null).
  flush(camera, now) {
    if (camera.version === this.sentVersion) return null;
    if (this.sequence >= 0xffffffff) return null;  // a page would need 136 years at 1 kHz
    const r = Object.assign(defaultFrameRequest(), camera.requestFields());
    r.client_id = this.clientId;
    r.sequence = ++this.sequence;
    r.flags = REQUEST_CAMERA;
    if (this.report) {
      r.flags |= REQUEST_LATENCY_REPORT;
      r.answered_sequence = this.report.sequence;
      r.answered_latency_us = this.report.latencyUs;
    }
    const bytes = encodeFrameRequest(r);
    this.send(bytes);
    this.sent += 1;
    this.sentVersion = camera.version;
    this.pending.set(requestEcho(this.clientId, r.sequence), { sequence: r.sequence, sentAt: now });
    if (this.pending.size > kPendingLimit) this.pending.delete(this.pending.keys().next().value);
    return r;
  }
}
