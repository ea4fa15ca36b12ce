#pragma once

#include <ompl/base/StateValidityChecker.h>
#include <Eigen/Core>
#include <atomic>
#include <memory>

#include "cdf_mppi/cdf/DistanceField.h"
#include "cdf_mppi/cdf/WorkspacesPerThread.h"
#include "cdf_mppi/collision/CheckerPerThread.h"
#include "cdf_mppi/collision/CollisionChecker.h"
#include "cdf_mppi/ompl/JointStateMap.h"

namespace cdf_mppi::planning {

/// OMPL state validity judged by the exact collision checker, with the
/// configuration space distance field (CDF) as clearance.
///
/// isValid() asks the exact FCL checker (CollisionChecker: obstacles and
/// self-collision), the judge of every success rate the project reports, so
/// an OMPL planner's path is judged like the paper's controller. clearance()
/// is the CDF value at the state (DistanceField::nearest, in radians; the
/// least over the fields): the joint-space distance to the nearest contact
/// configuration that the paper's controller keeps positive, and what OMPL's
/// clearance objectives and the benchmark's "solution clearance" then
/// measure. It is approximate: a field may miss the nearest basin and err
/// upwards. States that are not finite or leave the space's bounds are
/// invalid, never an error.
///
/// With Options::certifiedShortcut a state that every field certifies free
/// (DistanceField::certifiedDistance > 0) is accepted without the exact
/// check. That is sound only when the fields together cover everything the
/// checker judges: the obstacles and, when the checker checks
/// self-collision, the robot's own link pairs (a ContactLibraryCdf with
/// Options::selfPairs = CollisionChecker::selfCollisionPairs()).
///
/// Threads: safe to call from several threads at once, and without a common
/// lock: each thread checks with its own clone of the checker handed over at
/// construction (CheckerPerThread), and the fields are immutable.
class CdfStateValidityChecker : public ::ompl::base::StateValidityChecker {
 public:
  struct Options {
    /// Accept states the fields certify free without the exact check (see above).
    bool certifiedShortcut = false;
  };

  /// `checker` judges the states (its obstacles already set); `fields` give
  /// the clearance. Throws Error when the space does not map to the checker's
  /// robot's joints (JointStateMap), when a field is missing, or when a
  /// field is for another number of joints.
  CdfStateValidityChecker(const ::ompl::base::SpaceInformationPtr& si,
                          std::unique_ptr<CollisionChecker> checker, DistanceFields fields,
                          const Options& options);
  CdfStateValidityChecker(const ::ompl::base::SpaceInformationPtr& si,
                          std::unique_ptr<CollisionChecker> checker, DistanceFields fields)
      : CdfStateValidityChecker(si, std::move(checker), std::move(fields), Options()) {}
  ~CdfStateValidityChecker() override;

  bool isValid(const ::ompl::base::State* state) const override;
  /// The least field value (rad) at the state: negative inside a collision;
  /// 0 for a state that is not finite or out of bounds (itself invalid).
  double clearance(const ::ompl::base::State* state) const override;

  const DistanceFields& fields() const { return fields_.fields(); }
  const RobotModel& robot() const { return checkers_.robot(); }
  /// Exact (FCL) checks made by isValid since construction or the last reset.
  std::size_t exactChecks() const { return exactChecks_; }
  void resetExactChecks() { exactChecks_ = 0; }

 private:
  /// Reads the state's joint values into q; whether they are finite and in bounds.
  bool finiteAndInBounds(const ::ompl::base::State* state, Eigen::VectorXd& q) const;

  CheckerPerThread checkers_;
  WorkspacesPerThread fields_;  // the fields, with each thread's workspaces
  Options options_;
  JointStateMap joints_;
  mutable std::atomic<std::size_t> exactChecks_{0};
};

}  // namespace cdf_mppi::planning
