#pragma once

#include <cstdint>

namespace cdf_mppi {

/// Standard normal variates by the ziggurat method (Marsaglia and Tsang,
/// "The Ziggurat Method for Generating Random Variables", 2000) on a
/// xoshiro256+ generator. A few nanoseconds a draw, against tens for
/// std::normal_distribution over std::mt19937_64: sampling is most of an MPPI
/// step. The same seed gives the same stream on every platform.
class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed = 1) { reseed(seed); }
  void reseed(std::uint64_t seed);

  double operator()();
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  std::uint64_t next();

 private:
  double tail(std::int32_t hz, int iz);
  std::uint64_t state_[4];
};

}  // namespace cdf_mppi
