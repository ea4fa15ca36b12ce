#include "cdf_mppi/cdf/ContactSet.h"

#include <cmath>
#include <limits>

namespace cdf_mppi {

ContactSet::ContactSet(const RobotModel& robot, const CapsuleModel& capsules)
    : robot_(robot), capsules_(capsules) {}

double ContactSet::linkClearance(const Sphere& ball, int link, Workspace& ws,
                                 Eigen::VectorXd* gradient) const {
  const Eigen::Isometry3d& pose = ws.poses[link];
  const Eigen::Vector3d local = pose.inverse() * ball.centre;
  double best = std::numeric_limits<double>::infinity();
  Eigen::Vector3d nearest = Eigen::Vector3d::Zero();
  for (const Capsule& c : capsules_.capsules(link)) {
    const Eigen::Vector3d s = c.closestPoint(local);
    const double d = (local - s).norm() - c.radius;
    if (d < best) best = d, nearest = s;
  }
  if (gradient) {
    // Envelope theorem: only the motion of the nearest axis point matters.
    const Eigen::Vector3d s = pose * nearest;
    const Eigen::Vector3d offset = ball.centre - s;
    const double norm = offset.norm();
    if (norm > 1e-12)
      *gradient = -robot_.pointJacobian(ws.poses, link, s).transpose() * (offset / norm);
    else
      gradient->setZero(robot_.dof());
  }
  return best - ball.radius;
}

double ContactSet::clearance(const Eigen::VectorXd& q, const Sphere& ball, int link, Workspace& ws,
                             Eigen::VectorXd* gradient, int* touching) const {
  robot_.forwardKinematics(q, ws.poses);
  if (link >= 0) {
    if (touching) *touching = link;
    return linkClearance(ball, link, ws, gradient);
  }
  double best = std::numeric_limits<double>::infinity();
  int bestLink = -1;
  for (int l : capsules_.movingLinks()) {
    const double d = linkClearance(ball, l, ws, nullptr);
    if (d < best) best = d, bestLink = l;
  }
  if (touching) *touching = bestLink;
  if (gradient && bestLink >= 0) linkClearance(ball, bestLink, ws, gradient);
  return best;
}

ContactSet::Projection ContactSet::project(const Eigen::VectorXd& query, const Eigen::VectorXd& start,
                                           const Sphere& ball, int link, Workspace& ws,
                                           int iterations, double tolerance, double maxStep) const {
  Projection result;
  const Eigen::Index n = query.size();
  ws.x = start;
  double g = clearance(ws.x, ball, link, ws, &ws.gradient);
  ws.inverseHessian.setIdentity(n, n);
  double radius = maxStep;
  const auto merit = [&](const Eigen::VectorXd& x, double gx, double gradientNorm) {
    // |q - x| plus an exact penalty on the linearised joint-space distance
    // from x to the set; its weight must exceed the multiplier, which is 1.
    return (query - x).norm() + 2.0 * std::abs(gx) / gradientNorm;
  };
  for (int iter = 0; iter < iterations; ++iter) {
    const double norm2 = ws.gradient.squaredNorm();
    if (norm2 < 1e-18) break;  // a joint-independent link or a degenerate point
    ws.residual = query - ws.x;
    const double multiplier = ws.gradient.dot(ws.residual) / norm2;
    const double along = (ws.residual - multiplier * ws.gradient).norm();
    if (std::abs(g) < tolerance && along < 1e-10) break;  // q - x normal to the set
    // SQP step: minimise the quasi-Newton model of |q - x|^2 / 2 subject to
    // the linearised contact condition g + grad g . s = 0.
    ws.w.noalias() = ws.inverseHessian * ws.residual;
    ws.v.noalias() = ws.inverseHessian * ws.gradient;
    const double mu = (ws.gradient.dot(ws.w) + g) / ws.gradient.dot(ws.v);
    ws.step = ws.w - mu * ws.v;
    const double length = ws.step.norm();
    if (length > radius) ws.step *= radius / length;
    ws.trial = ws.x + ws.step;
    const double gTrial = clearance(ws.trial, ball, link, ws, &ws.trialGradient);
    const double trialNorm = ws.trialGradient.norm();
    if (!(trialNorm > 1e-9 &&
          merit(ws.trial, gTrial, trialNorm) <= merit(ws.x, g, std::sqrt(norm2)) + 1e-12)) {
      radius = std::min(radius, length) / 4;
      if (radius < 1e-12) break;
      continue;
    }
    // BFGS on the inverse Hessian of the Lagrangian |q - x|^2 / 2 + multiplier g.
    ws.change = ws.step + multiplier * (ws.trialGradient - ws.gradient);
    const double sy = ws.step.dot(ws.change);
    if (sy > 1e-12 * ws.step.norm() * ws.change.norm()) {
      ws.w.noalias() = ws.inverseHessian * ws.change;
      const double yHy = ws.change.dot(ws.w);
      ws.inverseHessian += ((sy + yHy) / (sy * sy)) * ws.step * ws.step.transpose() -
                           (ws.w * ws.step.transpose() + ws.step * ws.w.transpose()) / sy;
    }
    ws.x.swap(ws.trial);
    ws.gradient.swap(ws.trialGradient);
    g = gTrial;
    radius = std::min(maxStep, 2 * radius);
  }
  result.converged = std::abs(g) < tolerance;
  result.q = ws.x;
  result.distance = (query - ws.x).norm();
  return result;
}

}  // namespace cdf_mppi
