// SPDX-License-Identifier: LGPL-2.1-or-later
// codec/'s Decoder, compiled to WebAssembly (web/wasm/decoder_api.cpp), for
// the page and for the tests under node: the same decoder as balancedec.
//
//   const dec = await BalanceDecoder.create(moduleOrBytes);
//   const f = dec.decode(uint8array);
//   f.status: 'ok' (f.width, f.height, f.rgba: a view of the module's memory,
//   valid until the next call; f.key, f.frameNumber, f.alpha, f.quality,
//   f.requestEcho, f.missingSlices, f.invalidBlocks), 'missing-reference' (a
//   delta frame whose reference this decoder does not have: ask for a key
//   frame) or 'error' (f.kind, f.message: malformed input).
//
// A malformed frame traps inside the module (cxx_runtime.cpp: the decoder's
// exceptions are traps here).  The trap leaves the decoder's state as the
// native exception would, and a few hundred bytes of the objects the throw
// did not destroy; the shadow stack pointer is put back here.  After
// kErrorsPerInstance errors a fresh instance replaces the module's memory
// (with no reference: the next frame must be a key frame).

const kErrorsPerInstance = 64;
const kErrorKinds = ['none', 'missing-reference', 'bitstream', 'other'];

// Fetches and compiles balance_decoder.wasm (a URL, a Response or bytes).
export async function compileDecoder(source) {
  if (source instanceof WebAssembly.Module) return source;
  if (typeof source === 'string' || source instanceof URL) source = fetch(source);
  if (source && typeof source.then === 'function') source = await source;
  if (typeof Response !== 'undefined' && source instanceof Response) {
    if (!source.ok) throw new Error('balance_decoder.wasm: HTTP ' + source.status);
    source = await source.arrayBuffer();
  }
  return WebAssembly.compile(source);
}

export class BalanceDecoder {
  static async create(source) {
    const dec = new BalanceDecoder(await compileDecoder(source));
    await dec.reset();
    return dec;
  }

  constructor(module) {
    this.module = module;
    this.errors = 0;        // malformed frames since the instance was made
    this.totalErrors = 0;
    this.restarts = 0;
  }

  // A fresh instance: no reference, all memory new.
  async reset() {
    const instance = await WebAssembly.instantiate(this.module, {});
    this.x = instance.exports;
    this.x._initialize();
    this.handle = this.x.balance_decoder_new();
    this.input = 0;
    this.inputSize = 0;
    this.errors = 0;
  }

  _inputBuffer(size) {
    if (size > this.inputSize) {
      if (this.input) this.x.balance_free(this.input);
      this.inputSize = Math.max(size, 2 * this.inputSize, 65536);
      this.input = this.x.balance_alloc(this.inputSize);
    }
    return this.input;
  }

  decode(bytes) {
    if (this.errors >= kErrorsPerInstance)
      return { status: 'error', kind: 'restarting', message: 'decoder instance is being replaced' };
    const x = this.x;
    const p = this._inputBuffer(bytes.length);
    new Uint8Array(x.memory.buffer, p, bytes.length).set(bytes);
    const sp = x.__stack_pointer.value;
    let rgba;
    try {
      rgba = x.balance_decode(this.handle, p, bytes.length);
    } catch (e) {
      if (!(e instanceof WebAssembly.RuntimeError)) throw e;
      x.__stack_pointer.value = sp;
      const kind = kErrorKinds[x.balance_last_error_kind()] || 'other';
      const message = this._string(x.balance_last_error());
      this.errors += 1;
      this.totalErrors += 1;
      if (this.errors >= kErrorsPerInstance) {
        this.restarts += 1;
        this.pending = this.reset();  // decode() refuses until it is done
      }
      return { status: 'error', kind, message: message || String(e) };
    }
    if (rgba === 0) return { status: 'missing-reference' };
    const h = this.handle;
    const width = x.balance_decoder_width(h), height = x.balance_decoder_height(h);
    const alpha = x.balance_decoder_alpha(h);
    return {
      status: 'ok', width, height,
      rgba: new Uint8ClampedArray(x.memory.buffer, rgba, width * height * 4),
      key: x.balance_decoder_key(h) !== 0,
      frameNumber: x.balance_decoder_frame_number(h) >>> 0,
      alpha, quality: x.balance_quality_from_alpha(alpha),
      requestEcho: x.balance_decoder_request_echo(h) >>> 0,
      missingSlices: x.balance_decoder_missing_slices(h),
      invalidBlocks: x.balance_decoder_invalid_blocks(h),
    };
  }

  _string(p) {
    const m = new Uint8Array(this.x.memory.buffer);
    let e = p;
    while (m[e] !== 0) ++e;
    return new TextDecoder().decode(m.subarray(p, e));
  }
}
