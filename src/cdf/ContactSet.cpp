#include "cdf_mppi/cdf/ContactSet.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace cdf_mppi {

namespace {

/// Closest points of segments [p1, q1] and [p2, q2] (Ericson, Real-Time
/// Collision Detection, 5.1.9): parameters s and t along them.
void closestSegmentParameters(const Eigen::Vector3d& p1, const Eigen::Vector3d& q1,
                              const Eigen::Vector3d& p2, const Eigen::Vector3d& q2, double& s,
                              double& t) {
  const Eigen::Vector3d d1 = q1 - p1, d2 = q2 - p2, r = p1 - p2;
  const double a = d1.squaredNorm(), e = d2.squaredNorm(), f = d2.dot(r);
  constexpr double eps = 1e-18;
  if (a <= eps && e <= eps) {
    s = t = 0.0;
    return;
  }
  if (a <= eps) {
    s = 0.0;
    t = std::clamp(f / e, 0.0, 1.0);
    return;
  }
  const double c = d1.dot(r);
  if (e <= eps) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
    return;
  }
  const double b = d1.dot(d2), denominator = a * e - b * b;
  s = denominator > eps ? std::clamp((b * f - c * e) / denominator, 0.0, 1.0) : 0.0;
  t = (b * s + f) / e;
  if (t < 0.0) {
    t = 0.0;
    s = std::clamp(-c / a, 0.0, 1.0);
  } else if (t > 1.0) {
    t = 1.0;
    s = std::clamp((b - c) / a, 0.0, 1.0);
  }
}

}  // namespace

ContactSet::ContactSet(const RobotModel& robot, const std::vector<std::pair<int, int>>& selfPairs)
    : robot_(robot),
      chain_(robot),
      capsules_(robot, chain_),
      lower_(robot.lowerLimits()),
      upper_(robot.upperLimits()) {
  for (std::size_t l = 0; l < robot.links().size(); ++l) {
    const int link = static_cast<int>(l);
    if (robot.lastMovingJoint(link) >= 0) continue;
    const std::vector<ConvexSolid> solids = staticLinkSolids(robot, link, chain_.linkOffset(link));
    if (!solids.empty()) {
      staticSolids_.insert(staticSolids_.end(), solids.begin(), solids.end());
      continue;
    }
    for (Capsule c : linkCapsules(robot, link)) {
      c.a = chain_.linkOffset(link) * c.a;
      c.b = chain_.linkOffset(link) * c.b;
      static_.push_back(c);
    }
  }
  // Where each link's geometry lives: a body's capsule (body -1: a static
  // capsule), or a static solid.
  struct Part {
    int body = -1, capsule = -1, solid = -1;
  };
  const auto partsOf = [&](int link) {
    std::vector<Part> found;
    for (std::size_t k = 0; k < static_.size(); ++k)
      if (static_[k].link == link) found.push_back({-1, static_cast<int>(k), -1});
    for (std::size_t k = 0; k < staticSolids_.size(); ++k)
      if (staticSolids_[k].link == link) found.push_back({-1, -1, static_cast<int>(k)});
    for (int b = 0; b < bodyCount(); ++b)
      for (std::size_t k = 0; k < body(b).capsules.size(); ++k)
        if (body(b).capsules[k].link == link) found.push_back({b, static_cast<int>(k), -1});
    return found;
  };
  for (const auto& [linkA, linkB] : selfPairs) {
    for (const Part& a : partsOf(linkA)) {
      for (const Part& b : partsOf(linkB)) {
        if (a.body == b.body) continue;  // rigidly joined: their distance never changes
        if (a.solid >= 0 || b.solid >= 0) {
          const Part& solid = a.solid >= 0 ? a : b;
          const Part& moving = a.solid >= 0 ? b : a;
          pairWith(-1, moving.body).solids.emplace_back(solid.solid, moving.capsule);
          continue;
        }
        const bool aFirst = a.body < b.body;
        pairWith(aFirst ? a.body : b.body, aFirst ? b.body : a.body)
            .capsules.emplace_back(aFirst ? a.capsule : b.capsule, aFirst ? b.capsule : a.capsule);
      }
    }
  }
}

ContactSet::SelfPair& ContactSet::pairWith(int proximal, int distal) {
  auto it = std::find_if(selfPairs_.begin(), selfPairs_.end(), [&](const SelfPair& p) {
    return p.proximal == proximal && p.distal == distal;
  });
  if (it == selfPairs_.end()) {
    it = selfPairs_.insert(selfPairs_.end(), SelfPair());
    it->proximal = proximal, it->distal = distal;
  }
  return *it;
}

double ContactSet::pairClearance(int k, const Workspace& ws, double* gradient,
                                 std::pair<int, int>* links) const {
  const SelfPair& pair = selfPairs_[k];
  const CapsuleBody& distal = body(pair.distal);
  const KinematicChain::Frame& fd = ws.frames[distal.joint];
  double best = std::numeric_limits<double>::infinity();
  // The distal body's point nearest the other part, and the direction that
  // parts them there.
  Eigen::Vector3d point = Eigen::Vector3d::Zero(), normal = Eigen::Vector3d::Zero();
  for (const auto& [ia, ib] : pair.capsules) {
    const Capsule& ca = pair.proximal < 0 ? static_[ia] : body(pair.proximal).capsules[ia];
    Eigen::Vector3d a0 = ca.a, a1 = ca.b;
    if (pair.proximal >= 0) {
      const KinematicChain::Frame& fp = ws.frames[body(pair.proximal).joint];
      a0 = fp * a0;
      a1 = fp * a1;
    }
    const Capsule& cb = distal.capsules[ib];
    const Eigen::Vector3d b0 = fd * cb.a, b1 = fd * cb.b;
    double s = 0.0, t = 0.0;
    closestSegmentParameters(a0, a1, b0, b1, s, t);
    const Eigen::Vector3d pa = a0 + s * (a1 - a0), pb = b0 + t * (b1 - b0);
    const Eigen::Vector3d offset = pb - pa;
    const double norm = offset.norm(), d = norm - ca.outerRadius() - cb.outerRadius();
    if (d < best) {
      best = d, point = pb;
      normal = norm > 1e-12 ? Eigen::Vector3d(offset / norm) : Eigen::Vector3d::Zero();
      if (links) *links = {ca.link, cb.link};
    }
  }
  for (const auto& [solid, ib] : pair.solids) {
    const ConvexSolid& fixed = staticSolids_[solid];
    const Capsule& cb = distal.capsules[ib];
    const Eigen::Vector3d b0 = fd * cb.a, b1 = fd * cb.b;
    // 1e-9 m below the bound: its rounding cannot skip the nearest pair.
    if (fixed.clearanceBound(b0, b1) - 1e-9 - cb.outerRadius() >= best) continue;
    Eigen::Vector3d onAxis, away;
    const double d = fixed.segmentClearance(b0, b1, onAxis, away) - cb.outerRadius();
    if (d < best) {
      best = d, point = onAxis, normal = away;
      if (links) *links = {fixed.link, cb.link};
    }
  }
  if (gradient) {
    // Joints that move both parts leave their distance alone; the others
    // move only the distal point.
    const int shared = pair.proximal < 0 ? -1 : body(pair.proximal).joint;
    for (int j = 0; j <= distal.joint; ++j)
      gradient[j] = j <= shared
                        ? 0.0
                        : chain_.axis(ws.frames, j).cross(point - ws.frames[j].origin).dot(normal);
  }
  return best;
}

double ContactSet::clearance(const Condition& c, const double* x, Workspace& ws, double* gradient,
                             int* link) const {
  if (c.obstacle()) {
    chain_.forward(x, body(c.body).joint, ws.frames);
    return bodyClearance(c, ws, gradient, link);
  }
  chain_.forward(x, body(selfPairs_[c.body].distal).joint, ws.frames);
  return pairClearance(c.body, ws, gradient);
}

void ContactSet::place(const double* q, Workspace& ws) const {
  if (bodyCount() > 0) chain_.forward(q, capsules_.bodies().back().joint, ws.frames);
}

double ContactSet::bodyClearance(const Sphere& ball, int b, const Workspace& ws, double* gradient,
                                 int* link, Eigen::Vector3d* nearestPoint, int onlyLink) const {
  const CapsuleBody& body = capsules_.bodies()[b];
  const KinematicChain::Frame& frame = ws.frames[body.joint];
  const Eigen::Vector3d local = frame.rotation.transpose() * (ball.centre - frame.origin);
  double best = std::numeric_limits<double>::infinity();
  const Capsule* nearest = nullptr;
  Eigen::Vector3d corePoint = Eigen::Vector3d::Zero();
  for (const Capsule& c : body.capsules) {
    if (onlyLink >= 0 && c.link != onlyLink) continue;
    Eigen::Vector3d s;
    const double d = c.signedDistance(local, &s);
    if (d < best) best = d, nearest = &c, corePoint = s;
  }
  if (link) *link = nearest->link;
  if (nearestPoint) *nearestPoint = frame * corePoint;
  if (gradient) {
    // Envelope theorem: only the motion of the nearest core point matters.
    // Its direction to the ball is the normal but inside a rounded
    // cylinder's core, where the normal leaves by the nearest face.
    const Eigen::Vector3d s = frame * corePoint, offset = ball.centre - s;
    const double norm = offset.norm();
    Eigen::Vector3d n = norm > 1e-12 ? Eigen::Vector3d(offset / norm) : Eigen::Vector3d::Zero();
    if (best < -nearest->radius) {
      nearest->signedDistance(local, nullptr, &n);
      n = frame.rotation * n;
    }
    for (int j = 0; j <= body.joint; ++j)
      gradient[j] = -chain_.axis(ws.frames, j).cross(s - ws.frames[j].origin).dot(n);
  }
  return best - ball.radius;
}

namespace {

constexpr double kTolerance = 1e-10;  // of a least's place along an axis, [0, 1]

/// Brent's search for the least of a convex f on [a, b], returned in x and
/// fx: parabolic steps through the three best points where f is smooth (near
/// a solid's outside it is nearly quadratic about its least), golden-section
/// steps where it is not (inside, where it has kinks), until the bracket is
/// 2e-10 wide, as the 48 golden steps this replaces left it.
template <class F>
void brentSearch(const F& f, double a, double b, double& x, double& fx) {
  constexpr double kGolden = 0.3819660112501051;
  x = a + kGolden * (b - a);
  fx = f(x);
  double w = x, v = x, fw = fx, fv = fx;
  double step = 0.0, previous = 0.0;  // this step and the one before last
  for (int k = 0; k < 200; ++k) {
    const double middle = 0.5 * (a + b);
    if (std::abs(x - middle) <= 2 * kTolerance - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::abs(previous) > kTolerance) {
      const double r = (x - w) * (fx - fv), s = (x - v) * (fx - fw);
      double p = (x - v) * s - (x - w) * r, q = 2.0 * (s - r);
      if (q > 0)
        p = -p;
      else
        q = -q;
      const double older = previous;
      previous = step;
      // Taken only inside the bracket and shorter than half the step
      // before last, so that the bracket keeps shrinking.
      if (std::abs(p) < std::abs(0.5 * q * older) && p > q * (a - x) && p < q * (b - x)) {
        step = p / q;
        if (x + step - a < 2 * kTolerance || b - (x + step) < 2 * kTolerance)
          step = x < middle ? kTolerance : -kTolerance;
        parabolic = true;
      }
    }
    if (!parabolic) {
      previous = (x < middle ? b : a) - x;
      step = kGolden * previous;
    }
    const double u = std::abs(step) >= kTolerance ? x + step : x + std::copysign(kTolerance, step);
    const double fu = f(u);
    if (fu <= fx) {
      (u < x ? b : a) = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x)
        v = w, fv = fw, w = u, fw = fu;
      else if (fu <= fv || v == x || v == w)
        v = u, fv = fu;
    }
  }
}

/// The first place at or before x where f is `least` (f(x)): on a plateau
/// (an axis parallel to a face) every point is least, and the first one is
/// the answer, as the golden section gave it; found by bisection on the
/// plateau's left edge.
template <class F>
double plateauStart(const F& f, double x, double least) {
  constexpr double kFlat = 1e-14;  // m: rounding, not a slope
  if (f(x - 1e-6) > least + kFlat) return x;
  double lo = 0.0, hi = x;
  while (hi - lo > 2 * kTolerance) {
    const double middle = 0.5 * (lo + hi);
    (f(middle) <= least + kFlat ? hi : lo) = middle;
  }
  return hi;
}

/// The least of a convex f on [0, 1] and the first place it is reached.
/// Convexity settles an end at once: where f is no lower a step of 1e-9
/// inside (higher, at the far end, whose plateau would start earlier), the
/// least is there, to within that step. Otherwise Brent's search, and the
/// start of the plateau it may have landed on.
template <class F>
double convexMinimum(const F& f, double& at) {
  constexpr double kInside = 1e-9;
  const double f0 = f(0.0);
  if (f(kInside) >= f0) return at = 0.0, f0;
  const double f1 = f(1.0);
  if (f(1.0 - kInside) > f1) return at = 1.0, f1;
  double x = 0.0, fx = 0.0;
  brentSearch(f, kInside, 1.0, x, fx);
  at = plateauStart(f, x, fx);
  return fx;
}

}  // namespace

double ContactSet::bodyClearance(const FieldSolid& solid, int b, const Workspace& ws,
                                 double* gradient, int* link, Eigen::Vector3d* nearestPoint,
                                 int onlyLink) const {
  const CapsuleBody& body = capsules_.bodies()[b];
  const KinematicChain::Frame& frame = ws.frames[body.joint];
  // A capsule's lower bound: the distance at its axis's middle less half
  // the axis (the distance is 1-Lipschitz); one not below the best found is
  // not searched.
  const Eigen::Isometry3d toSolid = solid.pose.inverse();
  double best = std::numeric_limits<double>::infinity(), bestAt = 0.0;
  std::size_t nearest = 0;
  for (std::size_t k = 0; k < body.capsules.size(); ++k) {
    const Capsule& c = body.capsules[k];
    if (onlyLink >= 0 && c.link != onlyLink) continue;
    const Eigen::Vector3d start = toSolid * (frame * c.a);
    const Eigen::Vector3d along = toSolid.linear() * (frame.rotation * (c.b - c.a));
    if (solid.localSignedDistance(start + 0.5 * along) - 0.5 * along.norm() - c.outerRadius() >=
        best)
      continue;
    double at;
    const double d =
        convexMinimum([&](double t) { return solid.localSignedDistance(start + t * along); }, at) -
        c.outerRadius();
    if (d < best) best = d, bestAt = at, nearest = k;
  }
  const Capsule& c = body.capsules[nearest];
  const Eigen::Vector3d axisPoint = frame * (c.a + bestAt * (c.b - c.a));
  if (link) *link = c.link;
  Eigen::Vector3d n;
  const double depth = solid.signedDistance(axisPoint, &n);
  if (nearestPoint) *nearestPoint = axisPoint - depth * n;
  if (gradient) {
    // Envelope theorem, as for a ball: the nearest axis point moving along n.
    for (int j = 0; j <= body.joint; ++j)
      gradient[j] = chain_.axis(ws.frames, j).cross(axisPoint - ws.frames[j].origin).dot(n);
  }
  return best;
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

namespace {

/// y = H x for the leading n x n block of a column-major matrix.
void multiply(const ContactSet::Matrix& h, const ContactSet::Vector& x, int n,
              ContactSet::Vector& y) {
  const double* m = h.data();
  const Eigen::Index stride = h.rows();
  for (int i = 0; i < n; ++i)
    y[i] = 0.0;
  for (int j = 0; j < n; ++j) {
    const double xj = x[j];
    const double* column = m + j * stride;
    for (int i = 0; i < n; ++i)
      y[i] += column[i] * xj;
  }
}

}  // namespace

void ContactSet::sqpStep(const Vector& query, double g, int n, const Vector& lower,
                         const Vector& upper, Workspace& ws) const {
  // Minimise the quasi-Newton model of |q - x|^2 / 2 subject to the
  // linearised contact g + grad g . s = 0, over the coordinates not held by a
  // limit they push against (found by repeating with those fixed).
  bool fixed[kMax] = {};
  ws.w.resize(n);
  ws.v.resize(n);
  ws.step.resize(n);
  for (int pass = 0; pass <= n; ++pass) {
    ws.residual = query - ws.x;
    ws.change = ws.gradient;  // the gradient restricted to the free coordinates
    for (int i = 0; i < n; ++i)
      if (fixed[i]) ws.residual[i] = ws.change[i] = 0.0;
    multiply(ws.inverseHessian, ws.residual, n, ws.w);
    multiply(ws.inverseHessian, ws.change, n, ws.v);
    double curvature = 0.0, along = 0.0;
    for (int i = 0; i < n; ++i) {
      if (fixed[i]) ws.w[i] = ws.v[i] = 0.0;
      curvature += ws.change[i] * ws.v[i];
      along += ws.change[i] * ws.w[i];
    }
    const double mu = curvature > 1e-18 ? (along + g) / curvature : 0.0;
    bool changed = false;
    for (int i = 0; i < n; ++i) {
      ws.step[i] = ws.w[i] - mu * ws.v[i];
      if (fixed[i]) continue;
      if ((ws.x[i] <= lower[i] && ws.step[i] < 0) || (ws.x[i] >= upper[i] && ws.step[i] > 0))
        fixed[i] = changed = true;
    }
    if (!changed) return;
  }
}

ContactSet::Projection ContactSet::project(const Vector& query, const Vector& start,
                                           const Condition& condition, Workspace& ws,
                                           int iterations, double tolerance, double maxStep,
                                           const Matrix* model, double giveUpBeyond) const {
  const int n = dimension(condition);
  const Vector lower = lower_.head(n), upper = upper_.head(n);
  Projection result;
  ws.x = start.cwiseMax(lower).cwiseMin(upper);
  ws.gradient.resize(n);
  ws.trialGradient.resize(n);
  double g = clearance(condition, ws.x.data(), ws, ws.gradient.data());
  if (model != nullptr && model->rows() == n)
    ws.inverseHessian = *model;
  else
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
  // A rejected trial leaves x, its gradient and the quasi-Newton model as
  // they were, so the next iteration's step would be the same: it is kept
  // (ws.direction) rather than computed again, with its merit and scale.
  bool rejected = false;
  double multiplier = 0.0, scale = 0.0, length = 0.0, meritHere = 0.0;
  for (; result.iterations < iterations; ++result.iterations) {
    if (rejected) {
      ws.step = ws.direction;
    } else {
      const double norm2 = ws.gradient.squaredNorm();
      if (norm2 < 1e-18) break;  // no joint moves the body towards the ball
      multiplier = ws.gradient.dot(query - ws.x) / norm2;
      sqpStep(query, g, n, lower, upper, ws);
      // The penalty's scale is |grad g| over the coordinates the step may move
      // (sqpStep leaves that gradient in ws.change): with a joint held at its
      // limit the set is farther than g / |grad g|, and the full gradient's
      // norm would make the merit reject every step towards it.
      scale = ws.change.norm();
      if (scale < 1e-9) break;  // only held joints move the body towards the set
      length = ws.step.norm();
      if (std::abs(g) < tolerance && length < 1e-10) break;  // a local nearest point
      ws.direction = ws.step;
      meritHere = merit(ws.x, g, scale);
      if (std::abs(g) >= tolerance && (query - ws.x).norm() >= giveUpBeyond) break;
    }
    rejected = false;
    if (length > radius) ws.step *= radius / length;
    ws.trial = (ws.x + ws.step).cwiseMax(lower).cwiseMin(upper);
    const double gTrial = clearance(condition, ws.trial.data(), ws, ws.trialGradient.data());
    if (!(merit(ws.trial, gTrial, scale) <= meritHere + 1e-12)) {
      radius = std::min(radius, length) / 4;
      if (radius < 1e-12) break;
      rejected = true;
      continue;
    }
    // BFGS on the inverse Hessian of the Lagrangian |q - x|^2 / 2 + multiplier g.
    ws.step = ws.trial - ws.x;
    ws.change = ws.step + multiplier * (ws.trialGradient - ws.gradient);
    const double sy = ws.step.dot(ws.change);
    if (sy > 1e-12 * ws.step.norm() * ws.change.norm()) {
      // H += ((sy + y'Hy) / sy^2) s s' - (Hy s' + s y'H) / sy, H symmetric.
      multiply(ws.inverseHessian, ws.change, n, ws.w);
      const double a = (sy + ws.change.dot(ws.w)) / (sy * sy), b = 1.0 / sy;
      double* h = ws.inverseHessian.data();
      const Eigen::Index stride = ws.inverseHessian.rows();
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          h[j * stride + i] +=
              a * ws.step[i] * ws.step[j] - b * (ws.w[i] * ws.step[j] + ws.step[i] * ws.w[j]);
    }
    ws.x.swap(ws.trial);
    ws.gradient.swap(ws.trialGradient);
    g = gTrial;
    record(g);
    radius = std::min(maxStep, 2 * radius);
  }
  if (!result.converged) result.q = ws.x, result.distance = (query - ws.x).norm();
  result.model = ws.inverseHessian;
  return result;
}

}  // namespace cdf_mppi
