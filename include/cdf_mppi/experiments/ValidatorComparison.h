#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <vector>

#include "cdf_mppi/experiments/ProblemFactory.h"

namespace cdf_mppi::planning {

/// A motion a planner asks a motion validator about.
struct Motion {
  Eigen::VectorXd from, to;
};

/// `count` motions of the kind sampling planners check: a collision-free
/// first state (validators assume it valid) and an end up to `maxLength`
/// (rad) away in a uniformly random direction, clamped into the joint
/// limits. The same `seed` gives the same motions, so that runs compare.
std::vector<Motion> randomMotions(const Problem& problem, int count, double maxLength,
                                  std::uint64_t seed);

/// What CdfMotionValidator saves against OMPL's DiscreteMotionValidator,
/// and whether it stays sound doing so.
struct ValidatorComparison {
  int motions = 0, acceptedByCdf = 0, acceptedByDiscrete = 0;
  /// Motions the two judge differently: collisions thinner than the resolution.
  int disagreements = 0;
  /// Motions the CDF validator accepts that the exact checker finds
  /// colliding at the resolution (counted only when verifying).
  int unsound = 0;
  std::size_t cdfExactChecks = 0, cdfCertificates = 0, discreteExactChecks = 0;
  double cdfSeconds = 0.0, discreteSeconds = 0.0;  ///< in checkMotion alone
};

/// Both validators at `resolution` (rad) on the same motions. With `verify`,
/// each motion the CDF validator accepts is re-checked densely by the exact
/// checker: the soundness test, costly for many motions of a large robot.
/// `progress`, when given, hears the fraction done after each motion.
/// The space information's validity checking resolution is set for the
/// discrete validator and restored afterwards. Throws Error when the
/// problem's validity checker is not a CdfStateValidityChecker (whose
/// exact-check count is the discrete validator's).
ValidatorComparison compareMotionValidators(const Problem& problem,
                                            const std::vector<Motion>& motions, double resolution,
                                            bool verify,
                                            const std::function<void(double)>& progress = {});

}  // namespace cdf_mppi::planning
