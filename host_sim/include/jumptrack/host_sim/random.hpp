// Portable, self-contained random numbers for the simulator.
//
// std::mt19937_64's output sequence is fixed by the C++ standard; the distributions in <random>
// are not (libstdc++ and libc++ give different std::normal_distribution values). So uniforms
// are built from the raw 64-bit words here, and normals with Marsaglia's polar method, which
// needs only std::sqrt (correctly rounded by IEEE 754) and std::log. Same seed, same build
// platform: bit-identical numbers.
#pragma once

#include <cstdint>
#include <random>

namespace jt::sim {

/// SplitMix64 step (Steele, Lea, Flood 2014): a bijective 64-bit mixer, used to derive
/// independent stream seeds from one user seed.
std::uint64_t splitmix64(std::uint64_t& state);

/// Seed of sub-stream `stream` of `seed`. Each error source draws from its own stream, so that
/// e.g. switching dropped samples on does not change the noise of the samples kept.
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t stream);

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : engine_(seed) {}

  /// Raw 64-bit word of mt19937_64.
  std::uint64_t next_u64() { return engine_(); }
  /// Uniform in [0, 1), 53 random bits.
  double uniform();
  /// Standard normal N(0, 1) (Marsaglia polar method, second value cached).
  double normal();

 private:
  std::mt19937_64 engine_;
  double cached_normal_ = 0.0;
  bool has_cached_normal_ = false;
};

}  // namespace jt::sim
