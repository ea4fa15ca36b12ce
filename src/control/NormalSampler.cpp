#include "cdf_mppi/control/NormalSampler.h"

#include <cmath>
#include <cstdlib>

namespace cdf_mppi {

namespace {

constexpr double kTailStart = 3.442620;

}  // namespace

NormalSampler::Tables::Tables() {
  const double m1 = 2147483648.0;  // 2^31
  const double v = 9.91256303526217e-3;
  double d = 3.442619855899, t = d;
  const double q = v / std::exp(-0.5 * d * d);
  k[0] = static_cast<std::uint32_t>((d / q) * m1);
  k[1] = 0;
  w[0] = q / m1;
  w[127] = d / m1;
  f[0] = 1.0;
  f[127] = std::exp(-0.5 * d * d);
  for (int i = 126; i >= 1; --i) {
    d = std::sqrt(-2.0 * std::log(v / d + std::exp(-0.5 * d * d)));
    k[i + 1] = static_cast<std::uint32_t>((d / t) * m1);
    t = d;
    f[i] = std::exp(-0.5 * d * d);
    w[i] = d / m1;
  }
}

const NormalSampler::Tables& NormalSampler::Tables::get() {
  static const Tables tables;
  return tables;
}

void NormalSampler::reseed(std::uint64_t seed) {
  for (std::uint64_t& s : state_) {  // SplitMix64 fills the state
    std::uint64_t z = (seed += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    s = z ^ (z >> 31);
  }
}

double NormalSampler::tail(std::int32_t hz, int iz) {
  const Tables& tab = *tables_;
  for (;;) {
    const double x = hz * tab.w[iz];
    if (iz == 0) {  // the base strip: sample the tail beyond kTailStart
      double tx, ty;
      do {
        tx = -std::log(1.0 - uniform()) / kTailStart;
        ty = -std::log(1.0 - uniform());
      } while (ty + ty < tx * tx);
      return hz > 0 ? kTailStart + tx : -kTailStart - tx;
    }
    if (tab.f[iz] + uniform() * (tab.f[iz - 1] - tab.f[iz]) < std::exp(-0.5 * x * x)) return x;
    hz = static_cast<std::int32_t>(next() >> 32);
    iz = hz & 127;
    if (static_cast<std::uint32_t>(std::abs(static_cast<std::int64_t>(hz))) < tab.k[iz])
      return hz * tab.w[iz];
  }
}

}  // namespace cdf_mppi
