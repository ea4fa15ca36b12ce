#include "cdf_mppi/cdf/DistanceField.h"

#include <algorithm>

namespace cdf_mppi {

void DistanceField::nearest(const Eigen::VectorXd& q, FieldValue& out) const {
  out.distance = std::numeric_limits<double>::infinity();
  out.obstacle = out.selfPair = out.link = -1;
  FieldValue candidate;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    evaluate(q, i, candidate);
    if (candidate.distance < out.distance) std::swap(out, candidate);
  }
  if (out.obstacle < 0) out.gradient.setZero(q.size());
}

void DistanceField::within(const Eigen::VectorXd& q, double radius,
                           std::vector<FieldValue>& out) const {
  out.clear();
  FieldValue value;
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    evaluate(q, i, value);
    if (value.distance < radius) out.push_back(value);
  }
}

double DistanceField::collisionDepth(const Eigen::VectorXd& q) const {
  thread_local FieldValue value;
  nearest(q, value);
  return std::min(0.0, value.distance);
}

double DistanceField::collisionDepth(const Eigen::VectorXd& q, double* certified) const {
  const double depth = collisionDepth(q);
  if (certified) *certified = depth < 0 ? 0.0 : std::max(0.0, certifiedDistance(q));
  return depth;
}

FieldValue DistanceField::evaluate(const Eigen::VectorXd& q, std::size_t obstacle) const {
  FieldValue value;
  evaluate(q, obstacle, value);
  return value;
}

FieldValue DistanceField::nearest(const Eigen::VectorXd& q) const {
  FieldValue value;
  nearest(q, value);
  return value;
}

}  // namespace cdf_mppi
