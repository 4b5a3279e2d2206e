// SPDX-License-Identifier: LGPL-2.1-or-later
// The C API of codec/'s Decoder for WebAssembly (web/decoder.js loads it):
// the browser decodes with this project's decoder, not with a second one.
//
//   balance_decoder_new() / balance_decoder_free(d)
//   balance_alloc(n) / balance_free(p)       input buffers in the module's memory
//   balance_decode(d, p, n) -> RGBA pointer (width * 4 bytes a row), or 0 with
//                             balance_decoder_status(d) = kMissingReference
//   balance_decoder_width/height/frame_number/key/alpha/request_echo/
//   missing_slices/invalid_blocks(d)      of the frame last decoded
//   balance_quality_from_alpha(alpha)
//
// A delta frame without its reference is detected here, before the decoder
// would throw, so that the common case of a lost reference needs no
// exception.  Malformed input makes the decoder throw; cxx_runtime.cpp turns the
// throw into a trap that reaches the JavaScript caller, which reads
// balance_last_error() and restores the stack pointer (decoder.js).
#include <cstdint>
#include <cstdlib>
#include <vector>

#include "codec/decoder.h"
#include "codec/frame_header.h"
#include "codec/quant_tables.h"

namespace {

constexpr int kOk = 0;
constexpr int kMissingReference = 1;

struct WasmDecoder {
  balance::Decoder decoder;
  balance::FrameHeader header;  // of the frame last decoded
  std::vector<uint8_t> rgba;
  int status = kOk;
  bool have_last = false;  // header is a decoded frame (the reference's)
};

// What balance::Decoder::decode() would throw MissingReference for.
bool lacks_reference(const WasmDecoder &w, const balance::FrameHeader &h) {
  if (h.key) return false;
  return !w.decoder.has_reference() || !w.have_last || h.frame_number != w.header.frame_number + 1u ||
         h.width != w.header.width || h.height != w.header.height;
}

}  // namespace

#define BALANCE_EXPORT(name) extern "C" __attribute__((export_name(#name), used))

BALANCE_EXPORT(balance_alloc) void *balance_alloc(size_t n) { return std::malloc(n ? n : 1); }
BALANCE_EXPORT(balance_free) void balance_free(void *p) { std::free(p); }

BALANCE_EXPORT(balance_decoder_new) WasmDecoder *balance_decoder_new() { return new WasmDecoder; }
BALANCE_EXPORT(balance_decoder_free) void balance_decoder_free(WasmDecoder *d) { delete d; }

BALANCE_EXPORT(balance_decode) const uint8_t *balance_decode(WasmDecoder *d, const uint8_t *data, size_t size) {
  d->status = kOk;
  // Throws (traps) for a malformed header, as decode() would.
  balance::FrameHeader h = balance::parse_header(data, size);
  if (lacks_reference(*d, h)) {
    d->status = kMissingReference;
    return nullptr;
  }
  const size_t stride = static_cast<size_t>(h.width) * 4;
  d->rgba.resize(stride * h.height);
  d->have_last = false;
  d->header = d->decoder.decode(data, size, d->rgba.data(), stride);
  d->have_last = true;
  return d->rgba.data();
}

BALANCE_EXPORT(balance_decoder_status) int balance_decoder_status(const WasmDecoder *d) { return d->status; }
BALANCE_EXPORT(balance_decoder_width) int balance_decoder_width(const WasmDecoder *d) { return d->header.width; }
BALANCE_EXPORT(balance_decoder_height) int balance_decoder_height(const WasmDecoder *d) { return d->header.height; }
BALANCE_EXPORT(balance_decoder_frame_number) uint32_t balance_decoder_frame_number(const WasmDecoder *d) {
  return d->header.frame_number;
}
BALANCE_EXPORT(balance_decoder_key) int balance_decoder_key(const WasmDecoder *d) { return d->header.key ? 1 : 0; }
BALANCE_EXPORT(balance_decoder_alpha) float balance_decoder_alpha(const WasmDecoder *d) { return d->header.alpha; }
BALANCE_EXPORT(balance_decoder_request_echo) uint32_t balance_decoder_request_echo(const WasmDecoder *d) {
  return d->header.request_echo;
}
BALANCE_EXPORT(balance_decoder_missing_slices) int balance_decoder_missing_slices(const WasmDecoder *d) {
  return static_cast<int>(d->header.missing_slices());
}
BALANCE_EXPORT(balance_decoder_invalid_blocks) int balance_decoder_invalid_blocks(const WasmDecoder *d) {
  return static_cast<int>(d->decoder.invalid_blocks());
}
BALANCE_EXPORT(balance_quality_from_alpha) int balance_quality_from_alpha(float alpha) {
  return balance::quality_from_alpha(alpha);
}
