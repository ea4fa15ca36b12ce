#pragma once

#include <cstdint>
#include <cstdlib>

namespace cdf_mppi {

/// Standard normal variates by the ziggurat method (Marsaglia and Tsang,
/// "The Ziggurat Method for Generating Random Variables", 2000) on a
/// xoshiro256+ generator. A few nanoseconds a draw, against tens for
/// std::normal_distribution over std::mt19937_64: sampling is most of an MPPI
/// step. The same seed gives the same stream on every platform.
class NormalSampler {
 public:
  explicit NormalSampler(std::uint64_t seed = 1) : tables_(&Tables::get()) { reseed(seed); }
  void reseed(std::uint64_t seed);

  /// Inline, as it is drawn n times for each of an MPPI step's samples: the
  /// common case is one generator step, a compare and a multiply.
  double operator()() {
    const auto hz = static_cast<std::int32_t>(next() >> 32);
    const int iz = hz & 127;
    if (static_cast<std::uint32_t>(std::abs(static_cast<std::int64_t>(hz))) < tables_->k[iz])
      return hz * tables_->w[iz];
    return tail(hz, iz);
  }
  /// Uniform in [0, 1).
  double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }
  std::uint64_t next() {  // xoshiro256+
    const std::uint64_t result = state_[0] + state_[3];
    const std::uint64_t t = state_[1] << 17;
    state_[2] ^= state_[0];
    state_[3] ^= state_[1];
    state_[1] ^= state_[2];
    state_[0] ^= state_[3];
    state_[2] ^= t;
    state_[3] = (state_[3] << 45) | (state_[3] >> 19);
    return result;
  }

 private:
  /// The 128 layers of the ziggurat under exp(-x^2 / 2), made once.
  struct Tables {
    std::uint32_t k[128];
    double w[128], f[128];
    static const Tables& get();

   private:
    Tables();
  };

  double tail(std::int32_t hz, int iz);
  const Tables* tables_;
  std::uint64_t state_[4];
};

}  // namespace cdf_mppi
