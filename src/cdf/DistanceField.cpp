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

double DistanceField::collisionDepth(const Eigen::VectorXd& q) const {
  thread_local FieldValue value;
  nearest(q, value);
  return std::min(0.0, value.distance);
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
