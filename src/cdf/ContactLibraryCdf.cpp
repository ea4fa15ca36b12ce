#include "cdf_mppi/cdf/ContactLibraryCdf.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "cdf_mppi/Error.h"

namespace cdf_mppi {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr int kMaxStarts = 64;

double wrapAngle(double a) { return std::remainder(a, 2.0 * M_PI); }

/// Per-thread buffers of a query.
struct QueryBuffers {
  ContactSet::Workspace ws;
  std::vector<ContactSet::Vector> starts;
  std::vector<double> clearances;  // obstacle-major: [obstacle * bodies + body]
  std::vector<std::pair<double, int>> order;
};

QueryBuffers& buffers() {
  thread_local QueryBuffers b;
  return b;
}

/// Writes the field value of a contact configuration (of body b's
/// coordinates) at distance `distance`, signed by `sign`.
void setValue(const Eigen::VectorXd& q, const ContactSet::Vector& contact, double distance,
              double sign, FieldValue& out) {
  out.distance = sign * distance;
  out.gradient.setZero(q.size());
  if (distance > 1e-12)
    out.gradient.head(contact.size()) = sign * (q.head(contact.size()) - contact) / distance;
}

}  // namespace

ContactLibraryCdf::ContactLibraryCdf(std::shared_ptr<const RobotModel> robot,
                                     std::shared_ptr<const ContactLibrary> library,
                                     std::vector<Sphere> obstacles, const Options& options)
    : DistanceField(std::move(obstacles)),
      robot_(std::move(robot)),
      library_(std::move(library)),
      contacts_(*robot_),
      options_(options) {
  if (library_->robotHash() != robot_->hash() || library_->bodyCount() != contacts_.bodyCount())
    throw Error("ContactLibraryCdf: the contact library was built for another robot than '" +
                robot_->name() + "'");
  if (options_.libraryStarts < 0 || options_.iterations < 1 || !(options_.tolerance > 0))
    throw Error("ContactLibraryCdf: libraryStarts >= 0, iterations >= 1 and tolerance > 0 needed");
  for (const Sphere& s : this->obstacles())
    if (!s.centre.allFinite() || !(s.radius >= 0))
      throw Error("ContactLibraryCdf: an obstacle ball has a non-finite centre or negative radius");
}

void ContactLibraryCdf::starts(const Eigen::VectorXd& q, const Sphere& ball, int body,
                               std::vector<ContactSet::Vector>& out) const {
  starts(q, ball, body, options_.libraryStarts, out);
}

void ContactLibraryCdf::starts(const Eigen::VectorXd& q, const Sphere& ball, int body, int wanted,
                               std::vector<ContactSet::Vector>& out) const {
  const int n = contacts_.dimension(body);
  out.clear();
  out.emplace_back(q.head(n));
  if (wanted == 0) return;
  // The library holds contacts with points: a ball is touched first at its
  // surface point facing the body, so that point's cell is the one to read.
  Eigen::Vector3d target = ball.centre;
  if (ball.radius > 0) {
    ContactSet::Workspace& ws = buffers().ws;
    contacts_.place(q.data(), ws);
    Eigen::Vector3d nearest;
    contacts_.bodyClearance(ball, body, ws, nullptr, nullptr, &nearest);
    const Eigen::Vector3d towards = nearest - ball.centre;
    if (towards.norm() > 1e-9) target += ball.radius * towards.normalized();
  }
  // The library stores the cell at azimuth 0: compare q turned back by the
  // point's azimuth about joint 0, then turn the chosen ones forward.
  const Eigen::Vector3d local = contacts_.chain().firstJointFrame().inverse() * target;
  const double azimuth = std::atan2(local.y(), local.x());
  int count = 0;
  const float* stored = library_->cell(body, std::hypot(local.x(), local.y()), local.z(), &count);
  const int keep = std::min(std::min(wanted, count), kMaxStarts);
  double bestDistance[kMaxStarts];
  int best[kMaxStarts];
  int found = 0;
  for (int k = 0; k < count; ++k) {
    const float* c = stored + static_cast<std::size_t>(k) * n;
    double d = std::pow(wrapAngle(q[0] - azimuth - c[0]), 2);
    for (int j = 1; j < n; ++j) d += (q[j] - c[j]) * (q[j] - c[j]);
    if (found == keep && d >= bestDistance[keep - 1]) continue;
    int at = found < keep ? found++ : keep - 1;
    while (at > 0 && bestDistance[at - 1] > d) {
      bestDistance[at] = bestDistance[at - 1];
      best[at] = best[at - 1];
      --at;
    }
    bestDistance[at] = d;
    best[at] = k;
  }
  for (int i = 0; i < found; ++i) {
    const float* c = stored + static_cast<std::size_t>(best[i]) * n;
    ContactSet::Vector s(n);
    for (int j = 0; j < n; ++j) s[j] = c[j];
    s[0] = wrapAngle(c[0] + azimuth);
    out.push_back(s);
  }
}

void ContactLibraryCdf::evaluateFree(const Eigen::VectorXd& q, std::size_t obstacle,
                                     const double* clearances, double bound,
                                     FieldValue& out) const {
  QueryBuffers& buf = buffers();
  const Sphere& ball = obstacles()[obstacle];
  const int bodies = contacts_.bodyCount();
  // Bodies in order of their lower bound; stop once it exceeds the best found.
  std::pair<double, int> order[ContactSet::kMax];
  for (int b = 0; b < bodies; ++b) order[b] = {clearances[b] / contacts_.body(b).speedBound, b};
  std::sort(order, order + bodies);
  double best = kInf;
  int bestBody = -1;
  bool pruned = false;
  ContactSet::Vector contact;
  // A second, wider round (more stored starts, more iterations) only when the
  // first found no contact at all.
  for (int round = 0; round < 2 && bestBody < 0; ++round) {
    const int starts = round == 0 ? options_.libraryStarts : 4 * options_.libraryStarts + 4;
    const int iterations = round == 0 ? options_.iterations : 3 * options_.iterations;
    for (int k = 0; k < bodies; ++k) {
      const auto [lowerBound, b] = order[k];
      if (lowerBound >= std::min(best, bound)) {
        pruned = lowerBound >= bound;
        break;
      }
      this->starts(q, ball, b, starts, buf.starts);
      const ContactSet::Vector query = q.head(contacts_.dimension(b));
      for (const ContactSet::Vector& start : buf.starts) {
        const ContactSet::Projection p =
            contacts_.project(query, start, ball, b, buf.ws, iterations, options_.tolerance);
        if (p.converged && p.distance < best) best = p.distance, bestBody = b, contact = p.q;
      }
    }
    if (pruned) break;
  }
  out.obstacle = static_cast<int>(obstacle);
  if (bestBody < 0) {
    // No contact found: report what is certain, the lower bound (not below
    // the caller's bound when that is what stopped the search), no direction.
    const double lowerBound = bodies > 0 ? order[0].first : kInf;
    out.distance = pruned ? std::max(lowerBound, bound) : lowerBound;
    out.gradient.setZero(q.size());
    out.link = -1;
    return;
  }
  setValue(q, contact, best, 1.0, out);
  contacts_.clearance(contact.data(), ball, bestBody, buf.ws, nullptr, &out.link);
}

void ContactLibraryCdf::evaluateInside(const Eigen::VectorXd& q, std::size_t obstacle,
                                       const double* clearances, FieldValue& out) const {
  QueryBuffers& buf = buffers();
  const Sphere& ball = obstacles()[obstacle];
  // Leaving the collision means leaving every body q is inside: the distance
  // to the contact set of the deepest is the honest lower bound.
  double deepest = -1.0;
  ContactSet::Vector contact;
  int link = -1;
  for (int b = 0; b < contacts_.bodyCount(); ++b) {
    if (clearances[b] > 0) continue;
    const ContactSet::Vector query = q.head(contacts_.dimension(b));
    const ContactSet::Projection p =
        contacts_.project(query, query, ball, b, buf.ws, options_.iterations, options_.tolerance);
    // Unconverged: the linearised depth |g| / |grad g| stands in.
    double depth = p.distance;
    if (!p.converged) {
      double gradient[ContactSet::kMax];
      const double g = contacts_.clearance(query.data(), ball, b, buf.ws, gradient);
      const double norm = Eigen::Map<const Eigen::VectorXd>(gradient, query.size()).norm();
      depth = norm > 1e-12 ? std::abs(g) / norm : 0.0;
    }
    if (depth > deepest) {
      deepest = depth;
      contact = p.converged ? p.q : query;
      contacts_.clearance(query.data(), ball, b, buf.ws, nullptr, &link);
    }
  }
  out.obstacle = static_cast<int>(obstacle);
  out.link = link;
  setValue(q, contact, deepest, -1.0, out);
}

void ContactLibraryCdf::evaluate(const Eigen::VectorXd& q, std::size_t obstacle,
                                 FieldValue& out) const {
  QueryBuffers& buf = buffers();
  const int bodies = contacts_.bodyCount();
  buf.clearances.resize(bodies);
  contacts_.place(q.data(), buf.ws);
  bool inside = false;
  for (int b = 0; b < bodies; ++b) {
    buf.clearances[b] = contacts_.bodyClearance(obstacles()[obstacle], b, buf.ws);
    inside = inside || buf.clearances[b] <= 0;
  }
  if (inside)
    evaluateInside(q, obstacle, buf.clearances.data(), out);
  else
    evaluateFree(q, obstacle, buf.clearances.data(), kInf, out);
}

void ContactLibraryCdf::nearest(const Eigen::VectorXd& q, FieldValue& out) const {
  QueryBuffers& buf = buffers();
  const int bodies = contacts_.bodyCount();
  const std::size_t count = obstacles().size();
  buf.clearances.resize(count * bodies);
  buf.order.clear();
  contacts_.place(q.data(), buf.ws);
  bool inside = false;
  for (std::size_t i = 0; i < count; ++i) {
    double lowerBound = kInf;
    for (int b = 0; b < bodies; ++b) {
      const double g = contacts_.bodyClearance(obstacles()[i], b, buf.ws);
      buf.clearances[i * bodies + b] = g;
      lowerBound = std::min(lowerBound, g / contacts_.body(b).speedBound);
    }
    inside = inside || lowerBound <= 0;
    buf.order.emplace_back(lowerBound, static_cast<int>(i));
  }
  std::sort(buf.order.begin(), buf.order.end());
  const double* clearances = buf.clearances.data();
  out.distance = kInf;
  out.obstacle = out.link = -1;
  out.gradient.setZero(q.size());
  FieldValue candidate;
  for (const auto& [lowerBound, i] : buf.order) {
    if (inside && lowerBound > 0) break;  // in collision: only the colliding balls matter
    if (!inside && lowerBound >= out.distance) break;
    if (inside)
      evaluateInside(q, i, clearances + i * bodies, candidate);
    else
      evaluateFree(q, i, clearances + i * bodies, out.distance, candidate);
    if (candidate.distance < out.distance) std::swap(out, candidate);
  }
}

double ContactLibraryCdf::collisionDepth(const Eigen::VectorXd& q) const {
  QueryBuffers& buf = buffers();
  const int bodies = contacts_.bodyCount();
  buf.clearances.resize(bodies);
  contacts_.place(q.data(), buf.ws);
  double depth = 0.0;
  for (std::size_t i = 0; i < obstacles().size(); ++i) {
    bool inside = false;
    for (int b = 0; b < bodies; ++b) {
      buf.clearances[b] = contacts_.bodyClearance(obstacles()[i], b, buf.ws);
      inside = inside || buf.clearances[b] <= 0;
    }
    if (!inside) continue;
    thread_local FieldValue value;
    evaluateInside(q, i, buf.clearances.data(), value);
    depth = std::min(depth, value.distance);
    contacts_.place(q.data(), buf.ws);  // the projection moved the frames
  }
  return depth;
}

}  // namespace cdf_mppi
