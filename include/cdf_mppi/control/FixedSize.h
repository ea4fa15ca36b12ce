#pragma once

#include <Eigen/Core>
#include <type_traits>

namespace cdf_mppi {

/// Calls f(std::integral_constant<int, N>()) with N = n where n is the
/// joint count of a shipped robot (2, 6, 7), else with N = Eigen::Dynamic:
/// a kernel over the coordinates of each of an MPPI step's samples then
/// loops a known number of times, which the compiler unrolls. The
/// arithmetic is the same for every N.
template <typename Kernel>
void withFixedSize(Eigen::Index n, Kernel&& f) {
  switch (n) {
    case 2:
      f(std::integral_constant<int, 2>());
      return;
    case 6:
      f(std::integral_constant<int, 6>());
      return;
    case 7:
      f(std::integral_constant<int, 7>());
      return;
    default:
      f(std::integral_constant<int, Eigen::Dynamic>());
  }
}

/// n where N is Eigen::Dynamic, else N.
template <int N>
constexpr Eigen::Index fixedOr(Eigen::Index n) {
  return N == Eigen::Dynamic ? n : N;
}

}  // namespace cdf_mppi
