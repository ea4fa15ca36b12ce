#pragma once

#include <utility>
#include <vector>

namespace cdf_mppi {

/// Empties `used`, a buffer a loop refills at every call, moving its
/// elements to `spare` so that their own heap buffers (an Eigen vector's)
/// survive: appendRecycled() hands them out again, and a refill allocates
/// only while it grows past the most elements seen.
template <typename T>
void recycle(std::vector<T>& used, std::vector<T>& spare) {
  for (T& element : used)
    spare.push_back(std::move(element));
  used.clear();
}

/// Appends to `used` a spare element (holding whatever it held) where there
/// is one, else a new one; returns it.
template <typename T>
T& appendRecycled(std::vector<T>& used, std::vector<T>& spare) {
  if (spare.empty()) return used.emplace_back();
  used.push_back(std::move(spare.back()));
  spare.pop_back();
  return used.back();
}

}  // namespace cdf_mppi
