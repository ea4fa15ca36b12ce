#pragma once
// Between OMPL's RealVectorStateSpace states and the library's Eigen
// configurations (private to the OMPL plugin).

#include <ompl/base/State.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <Eigen/Core>
#include <memory>
#include <string>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::ompl::detail {

using RealVectorState = ::ompl::base::RealVectorStateSpace::StateType;

/// The joint values of a state of a RealVectorStateSpace of `dimension`, in place.
inline Eigen::Map<const Eigen::VectorXd> configuration(const ::ompl::base::State* state,
                                                       unsigned int dimension) {
  return {state->as<RealVectorState>()->values, static_cast<Eigen::Index>(dimension)};
}

inline void copyToState(const Eigen::VectorXd& q, ::ompl::base::State* state) {
  Eigen::Map<Eigen::VectorXd>(state->as<RealVectorState>()->values, q.size()) = q;
}

/// The bounds of a RealVectorStateSpace as vectors. Throws Error naming `who`
/// when the space is of another kind, so that a misuse is reported where it
/// is made rather than read as garbage later.
inline void realVectorBounds(const ::ompl::base::StateSpace& space, const std::string& who,
                             Eigen::VectorXd& lower, Eigen::VectorXd& upper) {
  const auto* rv = dynamic_cast<const ::ompl::base::RealVectorStateSpace*>(&space);
  if (rv == nullptr)
    throw Error(who + ": the state space '" + space.getName() +
                "' is not a RealVectorStateSpace of joint values");
  const ::ompl::base::RealVectorBounds& b = rv->getBounds();
  lower = Eigen::Map<const Eigen::VectorXd>(b.low.data(), static_cast<Eigen::Index>(b.low.size()));
  upper =
      Eigen::Map<const Eigen::VectorXd>(b.high.data(), static_cast<Eigen::Index>(b.high.size()));
}

/// A RealVectorStateSpace bounded by the joint limits.
inline std::shared_ptr<::ompl::base::RealVectorStateSpace> jointSpace(
    const Eigen::VectorXd& lower, const Eigen::VectorXd& upper) {
  const auto n = static_cast<unsigned int>(lower.size());
  auto space = std::make_shared<::ompl::base::RealVectorStateSpace>(n);
  ::ompl::base::RealVectorBounds bounds(n);
  for (unsigned int i = 0; i < n; ++i) {
    bounds.setLow(i, lower[i]);
    bounds.setHigh(i, upper[i]);
  }
  space->setBounds(bounds);
  return space;
}

}  // namespace cdf_mppi::ompl::detail
