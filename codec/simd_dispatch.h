// SPDX-License-Identifier: LGPL-2.1-or-later
// Run-time choice between the kernels' baseline path (x86-64 SSE2, or plain C++
// elsewhere) and their AVX2 path, the way libjpeg-turbo does it: the AVX2
// functions are compiled with __attribute__((target("avx2"))) in the same files
// as the baseline ones and are only called after __builtin_cpu_supports("avx2")
// said yes, so the library still runs on any x86-64 CPU.  Both paths perform the
// same IEEE float operations in the same order (no FMA, no reassociation), so
// they give bit-identical coefficients, bitstreams and pixels; the tests run
// both and compare.
//
// The AVX2 path is built by GCC (the project's compiler; it relies on
// `#pragma GCC target`); other compilers, such as the clang of the fuzz build,
// get the baseline path only.
//
// The environment variable BALANCE_SIMD=baseline (read once) turns AVX2 off, to
// time or check the baseline path in a running program.
#pragma once

namespace balance {

#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
#define BALANCE_HAVE_AVX2_PATH 1
#else
#define BALANCE_HAVE_AVX2_PATH 0
#endif

namespace detail {
extern bool g_simd_avx2;  // set during static initialisation (simd_dispatch.cpp)
}

// True when the AVX2 kernels are in use (one load: the kernels ask per block).
inline bool simd_avx2() { return detail::g_simd_avx2; }

// For tests: false forces the baseline path; true restores the default (AVX2 when
// the CPU and the environment allow it).  Not thread-safe against running codecs.
void simd_allow_avx2(bool allow);

}  // namespace balance
