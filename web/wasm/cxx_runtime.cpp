// SPDX-License-Identifier: LGPL-2.1-or-later
// The parts of the C++ runtime that Debian's wasm32 libc++abi leaves out.
//
// Thread-local destructors: the module is single-threaded and lives as long as
// the page, so they are registered nowhere and never run.
//
// Throwing without unwinding.  Debian's wasm32 libc++abi has no exception
// runtime (WebAssembly exception handling is not in its build), and clang
// lowers `throw` to __cxa_allocate_exception + __cxa_throw and drops `catch`.
// These two take the thrown object, keep its kind and what() for the caller,
// and trap: the trap ends the exported call and reaches JavaScript as a
// WebAssembly.RuntimeError, the way an exception would leave decode().
//
// Nothing is unwound: the objects alive in the frames between the throw and
// the export (a FrameHeader, a message string) are leaked, a few hundred bytes
// a malformed frame, and the shadow stack pointer is where the throw left it
// (decoder.js restores it).  The decoder's own state is what it is at the
// throw, exactly as natively after the exception (decoder.h says what an
// error leaves).  decoder.js starts a fresh instance every so many errors.
#include <cstddef>
#include <cstring>
#include <exception>
#include <typeinfo>

#include "codec/codec_error.h"

namespace {
// One exception at a time (nothing catches, so none is ever live with another).
alignas(16) unsigned char g_exception[512];
char g_message[256];
int g_kind = 0;  // 0 none, 1 MissingReference, 2 BitstreamError, 3 other
}  // namespace

extern "C" {

int __cxa_thread_atexit(void (*)(void *), void *, void *) noexcept { return 0; }

void *__cxa_allocate_exception(size_t size) noexcept {
  if (size > sizeof g_exception) __builtin_trap();
  return g_exception;
}

[[noreturn]] void __cxa_throw(void *object, std::type_info *type, void (*destructor)(void *)) {
  // Every exception the codec throws derives from std::exception (single
  // inheritance: the base is at offset 0).
  const auto *e = static_cast<const std::exception *>(object);
  std::strncpy(g_message, e->what(), sizeof g_message - 1);
  g_message[sizeof g_message - 1] = 0;
  g_kind = *type == typeid(balance::MissingReference) ? 1 : *type == typeid(balance::BitstreamError) ? 2 : 3;
  if (destructor) destructor(object);  // frees the message string the object holds
  __builtin_trap();
}

__attribute__((export_name("balance_last_error"), used)) const char *balance_last_error() { return g_message; }
__attribute__((export_name("balance_last_error_kind"), used)) int balance_last_error_kind() {
  const int k = g_kind;
  g_kind = 0;
  return k;
}

}  // extern "C"
