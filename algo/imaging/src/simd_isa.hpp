#pragma once
// The SIMD instruction set the kernels are compiled for, chosen once for
// kernels.cpp and kernels_icia.cpp (kernels::kPath reports it): SSE2 on
// x86-64, NEON on aarch64, else the scalar references only.
#if defined(__SSE2__)
#include <emmintrin.h>
#define AARVIS_KERNELS_SSE2 1
#elif defined(__aarch64__) && defined(__ARM_NEON)
#include <arm_neon.h>
#define AARVIS_KERNELS_NEON 1
#endif
