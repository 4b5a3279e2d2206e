// SPDX-License-Identifier: LGPL-2.1-or-later
// web/meson.build's check that clang can build C++ for wasm32-wasi.
#include <stdexcept>
#include <string>

thread_local std::string probe_name;

extern "C" __attribute__((export_name("probe"))) int probe(int x) {
  probe_name = std::to_string(x);
  if (x < 0) throw std::invalid_argument(probe_name);
  return static_cast<int>(probe_name.size());
}
