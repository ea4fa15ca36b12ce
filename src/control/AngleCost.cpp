#include "cdf_mppi/control/AngleCost.h"

#include <algorithm>
#include <cmath>

namespace cdf_mppi {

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
  for (Eigen::Index i = 0; i < motions.cols(); ++i) {
    const auto u = motions.col(i);
    const double norm = u.norm();
    double c = goalAngleWeight * unit(angleFromDot(u.dot(toGoal), norm, goalDistance));
    if (norm > 0)
      for (int k = 0; k < count; ++k)
        c += obstacleAngleWeight *
             obstacleAngle(u.dot(active[k]->gradient) / (norm * gradientNorms[k]));
    costs[i] = c;
  }
}

}  // namespace cdf_mppi
