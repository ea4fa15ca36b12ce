#include "cdf_mppi/control/PolyhedronProjection.h"

#include <algorithm>
#include <cmath>

namespace cdf_mppi {

namespace {
/// One dual coordinate step for a . u >= b: returns how far its multiplier moved.
double relax(const Eigen::VectorXd& a, double b, double& multiplier, Eigen::VectorXd& u) {
  const double next = std::max(0.0, multiplier + (b - a.dot(u)) / a.squaredNorm());
  u += (next - multiplier) * a;
  const double moved = std::abs(next - multiplier);
  multiplier = next;
  return moved;
}

/// The same for the box coordinate j: u_j >= lower_j (side 0), -u_j >= -upper_j.
double relaxBox(Eigen::Index j, int side, double bound, double& multiplier, Eigen::VectorXd& u) {
  const double sign = side == 0 ? 1.0 : -1.0;
  const double next = std::max(0.0, multiplier + (bound - sign * u[j]));
  u[j] += sign * (next - multiplier);
  const double moved = std::abs(next - multiplier);
  multiplier = next;
  return moved;
}
}  // namespace

bool projectOntoPolyhedron(const Polyhedron& p, Eigen::VectorXd& u,
                           std::vector<double>& multipliers, int maxSweeps) {
  const std::size_t m = p.normals.size();
  const Eigen::Index n = u.size();
  multipliers.assign(m + 2 * n, 0.0);
  for (int sweep = 0; sweep < maxSweeps; ++sweep) {
    double largest = 0.0;
    for (std::size_t i = 0; i < m; ++i)
      largest = std::max(largest, relax(p.normals[i], p.bounds[i], multipliers[i], u));
    for (Eigen::Index j = 0; j < n; ++j) {
      largest = std::max(largest, relaxBox(j, 0, p.lower[j], multipliers[m + 2 * j], u));
      largest = std::max(largest, relaxBox(j, 1, -p.upper[j], multipliers[m + 2 * j + 1], u));
    }
    if (largest < 1e-9) return true;
  }
  return false;
}

}  // namespace cdf_mppi
