// SPDX-License-Identifier: LGPL-2.1-or-later
// The page's orbit camera and what the mouse, wheel and keys do to it.  Pure
// state, no DOM (viewer.js feeds it events; tests/web/page_logic_test.mjs
// drives it under node).
//
// Azimuth, elevation, distance, fov and the focal point are the frame
// request's camera (frame_request.js; degrees, distance and focal point in
// largest volume sides, the focal point from the box centre, y up), kept
// inside the ranges the request allows.  A pan moves the focal point in the
// view plane, along the axes render/scene.cpp's camera_frame() gives the
// server's renderer: right = normalize(forward x (0, 1, 0)), up = right x
// forward, forward the direction from the eye to the focal point.

export const DEG_PER_PIXEL = 0.4;     // drag: a 450-pixel drag turns 180 degrees
export const ZOOM_PER_WHEEL = 0.0015;  // distance *= exp(deltaY * this): 100 wheel units ~ 16 %
export const KEY_STEP_DEG = 5;
export const KEY_ZOOM = 1.1;
export const MIN_DISTANCE = 0.01, MAX_DISTANCE = 100;
export const MAX_ELEVATION = 89.9;  // short of the pole, where the up vector turns
export const MAX_FOCAL = 10.0;  // per component: the request's bound (MAX_FOCAL_POINT)

const clamp = (v, lo, hi) => Math.min(hi, Math.max(lo, v));
// The view plane's right and up axes (world) for an orbit at this azimuth and
// elevation, as camera_frame() computes them (its elevation clamp included).
export function viewAxes(azimuth, elevation) {
  const az = (azimuth * Math.PI) / 180;
  const el = (clamp(elevation, -89.5, 89.5) * Math.PI) / 180;
  const f = [-Math.cos(el) * Math.sin(az), -Math.sin(el), -Math.cos(el) * Math.cos(az)];  // forward
  const n = Math.hypot(f[2], f[0]);  // |forward x (0, 1, 0)| = |(-f.z, 0, f.x)|
  const right = [-f[2] / n, 0, f[0] / n];
  const up = [
    right[1] * f[2] - right[2] * f[1],
    right[2] * f[0] - right[0] * f[2],
    right[0] * f[1] - right[1] * f[0],
  ];
  return { right, up };
}

// Azimuth in (-180, 180]: the request's |azimuth| <= 1e6 always holds.
const wrap = (a) => {
  const w = ((a + 180) % 360 + 360) % 360 - 180;
  return w === -180 ? 180 : w;
};

export class OrbitCamera {
  constructor(init = {}) {
    this.azimuth = init.azimuth ?? 30.0;  // volraysrc's defaults
    this.elevation = init.elevation ?? 20.0;
    this.distance = init.distance ?? 2.2;
    this.fov = init.fov ?? 35.0;
    this.focal = (init.focal ?? [0, 0, 0]).slice();  // the box centre
    this.version = 0;  // bumped by every change: the request loop sends on change
  }

  _changed() {
    this.version += 1;
    return true;
  }

  // A drag of (dx, dy) pixels: right turns the volume right, down tilts it down.
  rotate(dx, dy) {
    if (!dx && !dy) return false;
    this.azimuth = wrap(this.azimuth - dx * DEG_PER_PIXEL);
    this.elevation = clamp(this.elevation + dy * DEG_PER_PIXEL, -MAX_ELEVATION, MAX_ELEVATION);
    return this._changed();
  }

  // A shift-drag of (dx, dy) pixels on a view `height` pixels high: the
  // focal point follows the pointer (at the focal distance).
  pan(dx, dy, height) {
    if (!dx && !dy) return false;
    const perPixel = (2 * this.distance * Math.tan((this.fov * Math.PI) / 360)) / Math.max(1, height);
    return this._panBy(-dx * perPixel, dy * perPixel);
  }

  // A wheel step of deltaY (pixels, positive away from the user): zooms out.
  zoom(deltaY) {
    const d = clamp(this.distance * Math.exp(deltaY * ZOOM_PER_WHEEL), MIN_DISTANCE, MAX_DISTANCE);
    if (d === this.distance) return false;
    this.distance = d;
    return this._changed();
  }

  // Arrow keys orbit (with shift: pan by a tenth of the view), + and - zoom.
  key(name, shift = false) {
    const panStep = (this.distance * Math.tan((this.fov * Math.PI) / 360)) / 5;
    switch (name) {
      case 'ArrowLeft': return shift ? this._panBy(-panStep, 0) : this.rotate(-KEY_STEP_DEG / DEG_PER_PIXEL, 0);
      case 'ArrowRight': return shift ? this._panBy(panStep, 0) : this.rotate(KEY_STEP_DEG / DEG_PER_PIXEL, 0);
      case 'ArrowUp': return shift ? this._panBy(0, panStep) : this.rotate(0, -KEY_STEP_DEG / DEG_PER_PIXEL);
      case 'ArrowDown': return shift ? this._panBy(0, -panStep) : this.rotate(0, KEY_STEP_DEG / DEG_PER_PIXEL);
      case '+': case '=': return this.zoom(-Math.log(KEY_ZOOM) / ZOOM_PER_WHEEL);
      case '-': case '_': return this.zoom(Math.log(KEY_ZOOM) / ZOOM_PER_WHEEL);
      default: return false;
    }
  }

  // Moves the focal point by `right` and `up` along the view plane's axes.
  _panBy(right, up) {
    const a = viewAxes(this.azimuth, this.elevation);
    const next = this.focal.map((c, i) => clamp(c + right * a.right[i] + up * a.up[i], -MAX_FOCAL, MAX_FOCAL));
    if (next.every((c, i) => c === this.focal[i])) return false;
    this.focal = next;
    return this._changed();
  }

  // The request fields this camera sets (frame_request.js).
  requestFields() {
    return {
      azimuth: this.azimuth, elevation: this.elevation, distance: this.distance, fov: this.fov,
      focal: this.focal.slice(),
    };
  }
}
