#pragma once
// Pixel kernels with a SIMD path: the inner loops of Sobel, the 8-bit
// half-resolution downsample and the detector's NCC dot products.
//
// Every kernel has two entry points with the same contract:
//   kernels::scalar::f  the reference: plain loops, the definition;
//   kernels::f          the fast path: SSE2 on x86-64 (the baseline ISA, no
//                       run-time check needed), NEON on aarch64 (always
//                       present on ARMv8-A), else the scalar reference.
// The integer kernels are bit-exact: kernels::f == kernels::scalar::f for
// every input (imaging_tests, Kernels.*, on random rows of every width
// 1..67 and on odd and even image sizes; the aarch64 build runs the same
// tests on the NEON path under qemu). kernels::kPath names the path compiled
// in, so a test log shows which one it checked.
//
// Flight rules: no heap, no exceptions, loops bounded by the width arguments;
// the caller guarantees the pointers cover the ranges stated per kernel (the
// SIMD paths read and write nothing outside them: their vector tails fall
// back to the scalar loop, or for ncc_dot_row repeat the last 8 positions).
#include <cstddef>
#include <cstdint>

namespace aarvis::imaging::kernels {

enum class Path { kScalar, kSse2, kNeon };
extern const Path kPath;
const char* path_name(Path p) noexcept;

// Sobel, one output row: out[x] = min(255, (|gx| + |gy| + 2) >> 2) for x in
// [0, w), with a, b, c the rows above, at and below (already clamped at the
// image's top and bottom) and columns clamped at 0 and w - 1. smooth and
// diff are scratch of at least w + 2 int16 each. 1 <= w.
void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept;

// Half-resolution 8-bit downsample, one output row: d[x] = (a[2x] + a[2x+1] +
// b[2x] + b[2x+1] + 2) >> 2 for x in [0, dw); a and b hold 2 dw pixels.
void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept;

// NCC dot products of a tw x th template t (rows packed, tw apart) with nx
// consecutive windows of an 8-bit image: for x in [0, nx),
//   acc[x] = sum_{r < th, c < tw} t[r tw + c] * e[r e_stride + x + c]   (mod 2^32)
// e must cover th rows of nx + tw - 1 pixels. Exact below 2^32, which every
// template of <= 256 x 256 pixels is (255 x 255 per product).
void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept;

namespace scalar {
void sobel_row(const std::uint8_t* a, const std::uint8_t* b, const std::uint8_t* c,
               std::uint8_t* out, int w, std::int16_t* smooth, std::int16_t* diff) noexcept;
void downsample2_row_u8(const std::uint8_t* a, const std::uint8_t* b, std::uint8_t* d,
                        int dw) noexcept;
void ncc_dot_row(std::uint32_t* acc, const std::uint8_t* e, std::ptrdiff_t e_stride,
                 const std::uint8_t* t, int tw, int th, int nx) noexcept;
}  // namespace scalar

}  // namespace aarvis::imaging::kernels
