#include "cdf_mppi/control/AngleCost.h"

#include <algorithm>
#include <cmath>

namespace cdf_mppi {

double angleFromDot(double dot, double normA, double normB) {
  const double denominator = normA * normB;
  if (!(denominator > 0.0)) return M_PI / 2;
  return std::acos(std::clamp(dot / denominator, -1.0, 1.0));
}

double AngleCost::unit(double radians) const { return degrees ? radians * (180.0 / M_PI) : radians; }

double AngleCost::obstacleAngle(double cosine) const {
  const double angle = std::acos(std::clamp(cosine, -1.0, 1.0));
  if (angle < M_PI / 2) return 0.0;
  return unit(hingeObstacleAngle ? angle - M_PI / 2 : angle);
}

void AngleCost::score(const Eigen::MatrixXd& motions, const Eigen::VectorXd& toGoal,
                      const FieldValue& field, Eigen::VectorXd& costs) const {
  const double goalDistance = toGoal.norm();
  const bool obstacleOff = field.obstacle < 0 || obstacleTermInactive(field.distance, goalDistance);
  const double gradientNorm = field.gradient.norm();
  costs.resize(motions.cols());
  for (Eigen::Index i = 0; i < motions.cols(); ++i) {
    const auto u = motions.col(i);
    const double norm = u.norm();
    double c = goalAngleWeight * unit(angleFromDot(u.dot(toGoal), norm, goalDistance));
    if (!obstacleOff && norm > 0 && gradientNorm > 0)
      c += obstacleAngleWeight * obstacleAngle(u.dot(field.gradient) / (norm * gradientNorm));
    costs[i] = c;
  }
}

}  // namespace cdf_mppi
