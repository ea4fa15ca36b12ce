#include "cdf_mppi/ompl/JointStateMap.h"

#include <vector>

#include "cdf_mppi/Error.h"

namespace cdf_mppi::planning {

namespace ob = ::ompl::base;

namespace {

/// Appends the bounds of every real value of `space`, in copyToReals order.
void appendBounds(const ob::StateSpace& space, const std::string& who, std::vector<double>& lower,
                  std::vector<double>& upper) {
  if (const auto* rv = dynamic_cast<const ob::RealVectorStateSpace*>(&space)) {
    const ob::RealVectorBounds& bounds = rv->getBounds();
    if (bounds.low.size() != rv->getDimension())
      throw Error(who + ": the state space '" + space.getName() + "' has no bounds");
    lower.insert(lower.end(), bounds.low.begin(), bounds.low.end());
    upper.insert(upper.end(), bounds.high.begin(), bounds.high.end());
  } else if (const auto* compound = dynamic_cast<const ob::CompoundStateSpace*>(&space)) {
    for (const ob::StateSpacePtr& part : compound->getSubspaces())
      appendBounds(*part, who, lower, upper);
  } else {
    throw Error(who + ": joint " + std::to_string(lower.size()) + " lies in the state space '" +
                space.getName() +
                "', which is neither a RealVectorStateSpace nor a compound of them (only those "
                "give straight motions and joint limits as bounds)");
  }
}

Eigen::VectorXd toVector(const std::vector<double>& values) {
  return Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<Eigen::Index>(values.size()));
}

}  // namespace

JointStateMap::JointStateMap(const ob::StateSpacePtr& space, const std::string& who)
    : space_(space) {
  if (!space_) throw Error(who + ": no state space");
  std::vector<double> lower, upper;
  appendBounds(*space_, who, lower, upper);
  if (lower.empty())
    throw Error(who + ": the state space '" + space_->getName() + "' has no real values");
  lower_ = toVector(lower);
  upper_ = toVector(upper);
}

void JointStateMap::toConfiguration(const ob::State* state, Eigen::VectorXd& q) const {
  q.resize(lower_.size());
  for (unsigned int i = 0; i < dimension(); ++i)
    q[i] = *space_->getValueAddressAtIndex(state, i);
}

Eigen::VectorXd JointStateMap::configuration(const ob::State* state) const {
  Eigen::VectorXd q;
  toConfiguration(state, q);
  return q;
}

void JointStateMap::toState(const Eigen::VectorXd& q, ob::State* state) const {
  for (unsigned int i = 0; i < dimension(); ++i)
    *space_->getValueAddressAtIndex(state, i) = q[i];
}

std::shared_ptr<ob::RealVectorStateSpace> jointSpace(const Eigen::VectorXd& lower,
                                                     const Eigen::VectorXd& upper) {
  const auto n = static_cast<unsigned int>(lower.size());
  auto space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (unsigned int i = 0; i < n; ++i) {
    bounds.setLow(i, lower[i]);
    bounds.setHigh(i, upper[i]);
  }
  space->setBounds(bounds);
  return space;
}

}  // namespace cdf_mppi::planning
