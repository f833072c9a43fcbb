#pragma once
// Deterministic random numbers for the simulator.
//
// The standard distributions are not specified bit-for-bit (libstdc++ and
// libc++ differ), so the simulator uses its own generator (SplitMix64 to seed
// xoshiro256**) and its own normal variate (Box-Muller): a given seed gives the
// same numbers on every platform and library, which is what makes scenario
// output byte-identical for a seed.
#include <cstdint>

namespace aarvis::sim {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) noexcept;

  std::uint64_t next_u64() noexcept;
  // Uniform in [0, 1).
  double uniform() noexcept;
  // Uniform in [lo, hi).
  double uniform(double lo, double hi) noexcept { return lo + (hi - lo) * uniform(); }
  // Standard normal N(0, 1).
  double normal() noexcept;

 private:
  std::uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

// Derives an independent stream seed from a base seed and a stream number
// (e.g. turbulence, background, per-frame sensor noise).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream) noexcept;

}  // namespace aarvis::sim
