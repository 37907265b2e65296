#pragma once
/// @file rng.hpp
/// @brief The devices' random numbers: a small counter-free generator (SplitMix64 seeding a
/// xoshiro256**) and Box-Muller normals, written out here so that a seed gives the same stream
/// on every platform and standard library (std::normal_distribution does not promise that).

#include <cstdint>

namespace fssim::devices {

class Rng {
 public:
  /// `stream` separates independent devices drawing from one scenario seed.
  explicit Rng(uint64_t seed = 0, uint64_t stream = 0);
  /// Uniform 64-bit integer.
  uint64_t next();
  /// Uniform in [0, 1).
  double uniform();
  /// Standard normal (Box-Muller, one value per call; the pair's second is cached).
  double normal();

 private:
  uint64_t s_[4];
  double spare_ = 0.0;
  bool has_spare_ = false;
};

}  // namespace fssim::devices
