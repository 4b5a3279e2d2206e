// SPDX-License-Identifier: LGPL-2.1-or-later
// The frame request the page sends on its WebSocket: the same message, byte for
// byte, as control/frame_request.cpp's encode_frame_request() (version 3, 120
// bytes, little endian; frame_request.h has the table).  The checks are the
// same as validate_frame_request(), so the page never sends what the server
// would reject.  tests/web/frame_request_test.mjs compares this writer with
// the C++ one.

export const FRAME_REQUEST_VERSION = 3;
export const FRAME_REQUEST_SIZE = 120;
export const MAX_PRESET_NAME = 31;
export const MAX_AZIMUTH = 1.0e6;
export const MAX_TIMESTEP = 1 << 24;
export const MAX_FOCAL_POINT = 10.0;  // largest volume sides from the box centre, per component
export const REQUEST_CAMERA = 1 << 0;
export const REQUEST_TRANSFER_FUNCTION = 1 << 1;
export const REQUEST_TIMESTEP = 1 << 2;
export const REQUEST_LATENCY_REPORT = 1 << 3;
export const REQUEST_FLAGS_MASK = REQUEST_CAMERA | REQUEST_TRANSFER_FUNCTION | REQUEST_TIMESTEP | REQUEST_LATENCY_REPORT;
export const MAX_REPORTED_LATENCY_US = 600 * 1000 * 1000;

// Why a request is refused: the names of request_reject_name().
export class RequestError extends Error {
  constructor(reason, message) {
    super('frame request: ' + message);
    this.reason = reason;
  }
}

// The defaults are volraysrc's (FrameRequest in frame_request.h).
export function defaultFrameRequest() {
  return {
    client_id: 0, sequence: 0, flags: 0,
    azimuth: 30.0, elevation: 20.0, distance: 2.2, fov: 35.0,
    timestep: 0, transfer_function: '',
    answered_sequence: 0, answered_latency_us: 0,
    focal: [0.0, 0.0, 0.0],  // the box centre
  };
}

const isU32 = (v) => Number.isInteger(v) && v >= 0 && v <= 0xffffffff;

function checkRange(name, v, lo, hi) {
  // !(lo <= v && v <= hi) also rejects NaN.
  if (typeof v !== 'number' || !Number.isFinite(v) || !(lo <= v && v <= hi))
    throw new RequestError('range', name + ' out of range');
}

export function validateFrameRequest(r) {
  if (!isU32(r.client_id) || r.client_id === 0) throw new RequestError('range', 'client id 0');
  if (!isU32(r.sequence) || r.sequence === 0) throw new RequestError('range', 'sequence number 0');
  if (!isU32(r.flags) || (r.flags & ~REQUEST_FLAGS_MASK) !== 0) throw new RequestError('flags', 'unknown flag bits');
  checkRange('azimuth', r.azimuth, -MAX_AZIMUTH, MAX_AZIMUTH);
  checkRange('elevation', r.elevation, -90.0, 90.0);
  checkRange('distance', r.distance, 0.01, 100.0);
  checkRange('fov', r.fov, 1.0, 170.0);
  if (!Array.isArray(r.focal) || r.focal.length !== 3) throw new RequestError('range', 'focal point out of range');
  for (const c of r.focal) checkRange('focal point', c, -MAX_FOCAL_POINT, MAX_FOCAL_POINT);
  if (!Number.isInteger(r.timestep) || r.timestep < 0 || r.timestep > MAX_TIMESTEP)
    throw new RequestError('range', 'time step out of range');
  const name = r.transfer_function;
  if (typeof name !== 'string') throw new RequestError('name', 'preset name is not a string');
  if (name.length > MAX_PRESET_NAME) throw new RequestError('name', 'preset name too long');
  if (!/^[A-Za-z0-9._-]*$/.test(name))
    throw new RequestError('name', 'preset name has a character outside [A-Za-z0-9._-]');
  if ((r.flags & REQUEST_TRANSFER_FUNCTION) && name.length === 0)
    throw new RequestError('name', 'transfer function flag set without a name');
  if (!isU32(r.answered_sequence) || !isU32(r.answered_latency_us))
    throw new RequestError('range', 'latency report fields out of range');
  if (r.flags & REQUEST_LATENCY_REPORT) {
    if (r.answered_sequence === 0 || r.answered_sequence >= r.sequence)
      throw new RequestError('range', 'latency report for a sequence number that is not an earlier request');
    if (r.answered_latency_us > MAX_REPORTED_LATENCY_US)
      throw new RequestError('range', 'reported latency out of range');
  } else if (r.answered_sequence !== 0 || r.answered_latency_us !== 0) {
    throw new RequestError('flags', 'latency report fields set without the flag');
  }
}

// Encodes a valid request into a new 120-byte Uint8Array; throws RequestError.
export function encodeFrameRequest(r) {
  validateFrameRequest(r);
  const out = new Uint8Array(FRAME_REQUEST_SIZE);  // zero: the name's padding
  const v = new DataView(out.buffer);
  out.set([0x42, 0x4c, 0x52, 0x51], 0);  // "BLRQ"
  v.setUint16(4, FRAME_REQUEST_VERSION, true);
  v.setUint16(6, FRAME_REQUEST_SIZE, true);
  v.setUint32(8, r.client_id, true);
  v.setUint32(12, r.sequence, true);
  v.setFloat64(16, r.azimuth, true);
  v.setFloat64(24, r.elevation, true);
  v.setFloat64(32, r.distance, true);
  v.setFloat64(40, r.fov, true);
  v.setUint32(48, r.timestep, true);
  v.setUint32(52, r.flags, true);
  out[56] = r.transfer_function.length;
  for (let i = 0; i < r.transfer_function.length; ++i) out[57 + i] = r.transfer_function.charCodeAt(i);
  v.setUint32(88, r.answered_sequence, true);
  v.setUint32(92, r.answered_latency_us, true);
  for (let i = 0; i < 3; ++i) v.setFloat64(96 + 8 * i, r.focal[i], true);
  return out;
}

// request_echo(request_tag(client_id, sequence)) of frame_request.h: what the
// frame header's request echo holds for a frame that answers this request.
export function requestEcho(clientId, sequence) {
  if (clientId === 0 && sequence === 0) return 0;
  const e = (Math.imul(clientId, 0x9e3779b1) ^ sequence) >>> 0;
  return e !== 0 ? e : 1;
}
