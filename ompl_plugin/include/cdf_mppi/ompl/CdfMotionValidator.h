#pragma once

#include <ompl/base/MotionValidator.h>
#include <Eigen/Core>
#include <atomic>
#include <memory>
#include <mutex>
#include <utility>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/cdf/WorkspacesPerThread.h"
#include "cdf_mppi/collision/CheckerPerThread.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/ompl/JointStateMap.h"

namespace cdf_mppi::planning {

/// OMPL motion validation that steps along a joint-space segment by the
/// distance field's certified free radius instead of at a fixed resolution.
///
/// A configuration space distance field is 1-Lipschitz in q (the eikonal
/// property the paper builds on), so a certified distance d > 0 at q
/// (DistanceField::certifiedDistance) proves every configuration within d
/// of q (joint-space norm) free: the walk from s1 to s2 jumps by d wherever
/// d reaches the resolution. Where it does not, it steps by the resolution
/// like OMPL's DiscreteMotionValidator, and a point the fields do not
/// certify free at all is judged by the exact FCL checker. Far from
/// obstacles a segment thus costs a few field certificates and no exact
/// check; near them it degrades to the discrete check. Like OMPL's
/// validators it assumes s1 valid and checks s2.
///
/// Sound only when the fields together cover everything the checker judges:
/// the obstacles (as balls with their radii) and, when the checker checks
/// self-collision, the robot's own link pairs (a ContactLibraryCdf with
/// Options::selfPairs = CollisionChecker::selfCollisionPairs()).
///
/// Threads: as CdfStateValidityChecker, safe from several threads at once,
/// each checking with its own clone of the given checker; only the counts
/// OMPL's MotionValidator keeps are updated under a lock.
class CdfMotionValidator : public ::ompl::base::MotionValidator {
 public:
  /// `resolution`: joint-space step (rad) where the fields certify less.
  /// Throws Error on a space that does not map to the checker's robot's
  /// joints (JointStateMap), a missing or mismatched field, or a
  /// resolution that is not positive.
  CdfMotionValidator(const ::ompl::base::SpaceInformationPtr& si,
                     std::unique_ptr<CollisionChecker> checker, DistanceFields fields,
                     double resolution = 0.001);
  ~CdfMotionValidator() override;

  bool checkMotion(const ::ompl::base::State* s1, const ::ompl::base::State* s2) const override;
  /// On an invalid motion, `lastValid` gets the last configuration known
  /// free and its fraction of the segment.
  bool checkMotion(const ::ompl::base::State* s1, const ::ompl::base::State* s2,
                   std::pair<::ompl::base::State*, double>& lastValid) const override;

  double resolution() const { return resolution_; }
  /// Exact (FCL) checks made since construction or the last reset: what the
  /// field saves against DiscreteMotionValidator at the same resolution.
  std::size_t exactChecks() const { return exactChecks_; }
  /// Field certificates (certifiedDistance calls, one per field) made.
  std::size_t certificates() const { return certificates_; }
  void resetCheckCounts() { exactChecks_ = certificates_ = 0; }

 private:
  /// Walks from a to b; on a configuration in collision returns false with
  /// the fraction of the segment known free in `lastValid`.
  bool walk(const CollisionChecker& checker, const Eigen::VectorXd& a, const Eigen::VectorXd& b,
            double& lastValid) const;
  /// The radius the fields certify free around q: their least certified
  /// distance, or -infinity outside the bounds.
  double certifiedRadius(const Eigen::VectorXd& q) const;
  bool exactlyFree(const CollisionChecker& checker, const Eigen::VectorXd& q) const;
  bool check(const ::ompl::base::State* s1, const ::ompl::base::State* s2, double& lastValid) const;

  CheckerPerThread checkers_;
  WorkspacesPerThread fields_;  // the fields, with each thread's workspaces
  double resolution_;
  JointStateMap joints_;
  mutable std::mutex countsMutex_;  // guards MotionValidator's valid_ and invalid_
  mutable std::atomic<std::size_t> exactChecks_{0}, certificates_{0};
};

}  // namespace cdf_mppi::planning
