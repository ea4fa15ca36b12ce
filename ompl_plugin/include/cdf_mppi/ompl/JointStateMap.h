#pragma once

#include <ompl/base/StateSpace.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <Eigen/Core>
#include <memory>
#include <string>

namespace cdf_mppi::planning {

/// Where a configuration's joint values lie in the states of an OMPL state
/// space, and the joint limits the space's bounds give.
///
/// Joint i is the space's real value i (the order of copyToReals and
/// getValueAddressAtIndex). Every value must lie in a RealVectorStateSpace,
/// alone or inside a CompoundStateSpace, whose bounds are the joint's limits:
/// the field and the controller move in straight lines of R^n, which is what
/// such a space interpolates. A space of another kind (SO2's wrap-around,
/// SE3's quaternion) is refused, not misread.
class JointStateMap {
 public:
  /// Throws Error naming `who` and the offending subspace.
  JointStateMap(const ::ompl::base::StateSpacePtr& space, const std::string& who);

  unsigned int dimension() const { return static_cast<unsigned int>(lower_.size()); }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }

  /// The joint values of `state`, into q (resized to dimension()).
  void toConfiguration(const ::ompl::base::State* state, Eigen::VectorXd& q) const;
  Eigen::VectorXd configuration(const ::ompl::base::State* state) const;
  /// Writes q's joint values into `state`; other parts of the state are kept.
  void toState(const Eigen::VectorXd& q, ::ompl::base::State* state) const;

 private:
  ::ompl::base::StateSpacePtr space_;
  Eigen::VectorXd lower_, upper_;
};

/// A RealVectorStateSpace bounded by the joint limits.
std::shared_ptr<::ompl::base::RealVectorStateSpace> jointSpace(const Eigen::VectorXd& lower,
                                                               const Eigen::VectorXd& upper);

}  // namespace cdf_mppi::planning
