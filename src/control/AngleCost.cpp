#include "cdf_mppi/control/AngleCost.h"

#include <algorithm>
#include <cmath>

#include "cdf_mppi/control/FixedSize.h"

namespace cdf_mppi {

namespace {

/// a . b over n coordinates, in pairs as Eigen's SSE2 reductions add up to
/// seven of them (even and odd coordinates apart, then together): the same
/// sums as Eigen's dot() and norm() gave, without their dispatch on
/// dynamic sizes.
inline double dot(const double* a, const double* b, Eigen::Index n) {
  double even = 0.0, odd = 0.0;
  Eigen::Index k = 0;
  for (; k + 1 < n; k += 2) {
    even += a[k] * b[k];
    odd += a[k + 1] * b[k + 1];
  }
  double sum = even + odd;
  if (k < n) sum += a[k] * b[k];
  return sum;
}

}  // namespace

double angleFromDot(double dot, double normA, double normB) {
  const double denominator = normA * normB;
  if (!(denominator > 0.0)) return M_PI / 2;
  return std::acos(std::clamp(dot / denominator, -1.0, 1.0));
}

double AngleCost::unit(double radians) const {
  return degrees ? radians * (180.0 / M_PI) : radians;
}

double AngleCost::obstacleAngle(double cosine) const {
  // acos(cosine) < pi/2 in double precision for any cosine above 1e-15: the
  // motions that leave the obstacle skip the arc cosine.
  if (cosine > 1e-15) return 0.0;
  const double angle = std::acos(std::clamp(cosine, -1.0, 1.0));
  if (angle < M_PI / 2) return 0.0;
  return unit(hingeObstacleAngle ? angle - M_PI / 2 : angle);
}

void AngleCost::score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal,
                      const FieldValue& field, Eigen::VectorXd& costs) const {
  score(motions, toGoal, &field, 1, costs);
}

void AngleCost::score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal,
                      const std::vector<FieldValue>& fields, Eigen::VectorXd& costs) const {
  score(motions, toGoal, fields.data(), static_cast<int>(fields.size()), costs);
}

void AngleCost::score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal,
                      const FieldValue* fields, int fieldCount, Eigen::VectorXd& costs) const {
  const double goalDistance = toGoal.norm();
  // The fields whose obstacle term is on at this state, with |grad|.
  const FieldValue* active[8];
  double gradientNorms[8];
  int count = 0;
  for (int k = 0; k < fieldCount; ++k) {
    const FieldValue& f = fields[k];
    const double norm = f.gradient.size() == toGoal.size() ? f.gradient.norm() : 0.0;
    if (count < 8 && norm > 0 && !obstacleTermInactive(f.distance, goalDistance))
      active[count] = &f, gradientNorms[count++] = norm;
  }
  costs.resize(motions.cols());
  withFixedSize(motions.rows(), [&](auto size) {
    const Eigen::Index n = fixedOr<decltype(size)::value>(motions.rows());
    for (Eigen::Index i = 0; i < motions.cols(); ++i) {
      const double* u = motions.data() + i * n;
      const double norm = std::sqrt(dot(u, u, n));
      double c = goalAngleWeight * unit(angleFromDot(dot(u, toGoal.data(), n), norm, goalDistance));
      if (norm > 0)
        for (int k = 0; k < count; ++k)
          c += obstacleAngleWeight *
               obstacleAngle(dot(u, active[k]->gradient.data(), n) / (norm * gradientNorms[k]));
      costs[i] = c;
    }
  });
}

}  // namespace cdf_mppi
