// Whether this build can hold AVX2+FMA (and AVX-512) kernels: on x86-64 with GCC or Clang,
// functions marked __attribute__((target("avx2,fma"))) or target("avx512f,avx2,fma") are
// compiled beside their portable twins, and the caller picks one at run time by the CPU's
// features (projection_kernel_supported). Elsewhere (wasm, ARM) only the portable bodies exist.
#pragma once

#if defined(__x86_64__) && defined(__GNUC__)
#define AVHMM_AVX2_KERNEL 1
#include <immintrin.h>
#else
#define AVHMM_AVX2_KERNEL 0
#endif
