#pragma once

#include <Eigen/Core>
#include <vector>

namespace cdf_mppi {

/// Half-spaces a_i . u >= b_i and a box lower <= u <= upper: the controls a
/// control barrier allows.
struct Polyhedron {
  std::vector<Eigen::VectorXd> normals;  ///< a_i
  std::vector<double> bounds;            ///< b_i
  Eigen::VectorXd lower, upper;
};

/// Replaces `u` by the nearest point of `p` (Euclidean), by Hildreth's
/// method: cyclic projection in the dual, which converges to the exact
/// projection where alternating projections would only reach some point of
/// the intersection. Sweeps until no multiplier moves by more than 1e-9, at
/// most `maxSweeps`: half-spaces with nearly opposite normals (an arm
/// pinched between two obstacles) converge slowly, by some 1 - phi^2 per
/// sweep where pi - phi is the angle between them, so 2000 sweeps resolve
/// phi down to about 0.1 rad. Short of convergence `u` is the last iterate,
/// which may still violate some half-space; returns whether it converged.
/// `multipliers` is working memory.
bool projectOntoPolyhedron(const Polyhedron& p, Eigen::VectorXd& u,
                           std::vector<double>& multipliers, int maxSweeps = 2000);

}  // namespace cdf_mppi
