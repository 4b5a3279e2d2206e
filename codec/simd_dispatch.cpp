// SPDX-License-Identifier: LGPL-2.1-or-later
#include "codec/simd_dispatch.h"

#include <cstdlib>
#include <cstring>

namespace balance {

namespace {
bool detect() {
#if BALANCE_HAVE_AVX2_PATH
  const char *env = std::getenv("BALANCE_SIMD");
  if (env && std::strcmp(env, "baseline") == 0) return false;
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2");
#else
  return false;
#endif
}

}  // namespace

namespace detail {
bool g_simd_avx2 = detect();
}

void simd_allow_avx2(bool allow) { detail::g_simd_avx2 = allow && detect(); }

}  // namespace balance
