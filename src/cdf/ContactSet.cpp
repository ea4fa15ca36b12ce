#include "cdf_mppi/cdf/ContactSet.h"

#include <cmath>
#include <limits>

namespace cdf_mppi {

ContactSet::ContactSet(const RobotModel& robot)
    : robot_(robot),
      chain_(robot),
      capsules_(robot, chain_),
      lower_(robot.lowerLimits()),
      upper_(robot.upperLimits()) {}

void ContactSet::place(const double* q, Workspace& ws) const {
  if (bodyCount() > 0) chain_.forward(q, capsules_.bodies().back().joint, ws.frames);
}

double ContactSet::bodyClearance(const Sphere& ball, int b, const Workspace& ws, double* gradient,
                                 int* link, Eigen::Vector3d* nearestPoint) const {
  const CapsuleBody& body = capsules_.bodies()[b];
  const KinematicChain::Frame& frame = ws.frames[body.joint];
  const Eigen::Vector3d local = frame.rotation.transpose() * (ball.centre - frame.origin);
  double best = std::numeric_limits<double>::infinity();
  const Capsule* nearest = nullptr;
  Eigen::Vector3d axisPoint = Eigen::Vector3d::Zero();
  for (const Capsule& c : body.capsules) {
    const Eigen::Vector3d s = c.closestPoint(local);
    const double d = (local - s).norm() - c.radius;
    if (d < best) best = d, nearest = &c, axisPoint = s;
  }
  if (link) *link = nearest->link;
  if (nearestPoint) *nearestPoint = frame * axisPoint;
  if (gradient) {
    // Envelope theorem: only the motion of the nearest axis point matters.
    const Eigen::Vector3d s = frame * axisPoint;
    const Eigen::Vector3d offset = ball.centre - s;
    const double norm = offset.norm();
    const Eigen::Vector3d n = norm > 1e-12 ? Eigen::Vector3d(offset / norm) : Eigen::Vector3d::Zero();
    for (int j = 0; j <= body.joint; ++j)
      gradient[j] = -chain_.axis(ws.frames, j).cross(s - ws.frames[j].origin).dot(n);
  }
  return best - ball.radius;
}

double ContactSet::clearance(const double* q, const Sphere& ball, int b, Workspace& ws,
                             double* gradient, int* link) const {
  chain_.forward(q, body(b).joint, ws.frames);
  return bodyClearance(ball, b, ws, gradient, link);
}

double ContactSet::clearance(const double* q, const Sphere& ball, Workspace& ws,
                             int* bestBody) const {
  place(q, ws);
  double best = std::numeric_limits<double>::infinity();
  for (int b = 0; b < bodyCount(); ++b) {
    const double d = bodyClearance(ball, b, ws, nullptr, nullptr);
    if (d < best) {
      best = d;
      if (bestBody) *bestBody = b;
    }
  }
  return best;
}

void ContactSet::sqpStep(const Vector& query, double g, int n, const Vector& lower,
                         const Vector& upper, Workspace& ws) const {
  // Minimise the quasi-Newton model of |q - x|^2 / 2 subject to the
  // linearised contact g + grad g . s = 0, over the coordinates not held by a
  // limit they push against (found by repeating with those fixed).
  bool fixed[kMax] = {};
  for (int pass = 0; pass <= n; ++pass) {
    ws.residual = query - ws.x;
    ws.change = ws.gradient;  // the gradient restricted to the free coordinates
    for (int i = 0; i < n; ++i)
      if (fixed[i]) ws.residual[i] = ws.change[i] = 0.0;
    ws.w.noalias() = ws.inverseHessian * ws.residual;
    ws.v.noalias() = ws.inverseHessian * ws.change;
    for (int i = 0; i < n; ++i)
      if (fixed[i]) ws.w[i] = ws.v[i] = 0.0;
    const double curvature = ws.change.dot(ws.v);
    const double mu = curvature > 1e-18 ? (ws.change.dot(ws.w) + g) / curvature : 0.0;
    ws.step = ws.w - mu * ws.v;
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      if (fixed[i]) continue;
      if ((ws.x[i] <= lower[i] && ws.step[i] < 0) || (ws.x[i] >= upper[i] && ws.step[i] > 0))
        fixed[i] = changed = true;
    }
    if (!changed) return;
  }
}

ContactSet::Projection ContactSet::project(const Vector& query, const Vector& start,
                                           const Sphere& ball, int b, Workspace& ws,
                                           int iterations, double tolerance,
                                           double maxStep) const {
  const int n = dimension(b);
  const Vector lower = lower_.head(n), upper = upper_.head(n);
  Projection result;
  ws.x = start.cwiseMax(lower).cwiseMin(upper);
  ws.gradient.resize(n);
  ws.trialGradient.resize(n);
  double g = clearance(ws.x.data(), ball, b, ws, ws.gradient.data());
  ws.inverseHessian.setIdentity(n, n);
  double radius = maxStep;
  // The nearest iterate on the set so far: what is returned if later
  // iterations end off the set.
  const auto record = [&](double gx) {
    if (std::abs(gx) >= tolerance) return;
    const double d = (query - ws.x).norm();
    if (!result.converged || d < result.distance) {
      result.converged = true;
      result.distance = d;
      result.q = ws.x;
    }
  };
  record(g);
  const auto merit = [&](const Vector& x, double gx, double scale) {
    // |q - x| plus an exact penalty on |g| scaled to joint-space distance by
    // the current |grad g| (the same scale for both sides of a comparison);
    // its weight must exceed the multiplier, which is 1.
    return (query - x).norm() + 2.0 * std::abs(gx) / scale;
  };
  for (int iter = 0; iter < iterations; ++iter) {
    const double norm2 = ws.gradient.squaredNorm();
    if (norm2 < 1e-18) break;  // no joint moves the body towards the ball
    const double multiplier = ws.gradient.dot(query - ws.x) / norm2;
    sqpStep(query, g, n, lower, upper, ws);
    const double length = ws.step.norm();
    if (std::abs(g) < tolerance && length < 1e-10) break;  // a local nearest point
    if (length > radius) ws.step *= radius / length;
    ws.trial = (ws.x + ws.step).cwiseMax(lower).cwiseMin(upper);
    const double gTrial = clearance(ws.trial.data(), ball, b, ws, ws.trialGradient.data());
    const double scale = std::sqrt(norm2);
    if (!(merit(ws.trial, gTrial, scale) <= merit(ws.x, g, scale) + 1e-12)) {
      radius = std::min(radius, length) / 4;
      if (radius < 1e-12) break;
      continue;
    }
    // BFGS on the inverse Hessian of the Lagrangian |q - x|^2 / 2 + multiplier g.
    ws.step = ws.trial - ws.x;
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
    record(g);
    radius = std::min(maxStep, 2 * radius);
  }
  if (!result.converged) result.q = ws.x, result.distance = (query - ws.x).norm();
  return result;
}

}  // namespace cdf_mppi
